#include "mrcs/overlay.h"

#include <cmath>
#include <cstdlib>

namespace mrcs {

glm::u8vec3 level_colour(int level) {
    switch (level) {
    case 0: return {255, 220, 0};
    case 1: return {0, 200, 255};
    case 2: return {255, 0, 200};
    default: return {255, 128, 0};
    }
}

namespace {

// Where a VPL shows: its projected position, or a sun's direction on the image (its border when
// outside the view).
std::optional<vec2> marker_position(const ImageCamera& camera, const Vpl& vpl) {
    if (vpl.kind == Vpl::Kind::Directional) return camera.direction_marker(-vpl.normal);
    return camera.project(vpl.position);
}

}  // namespace

glm::u8vec3 region_colour(uint32_t region) {
    // Hues by the golden ratio, so that neighbouring numbers differ.
    const float h = std::fmod(static_cast<float>(region) * 0.618034f, 1.0f) * 6.0f;
    const float x = 1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f);
    const int sector = static_cast<int>(h);
    const vec3 c = sector == 0 ? vec3(1, x, 0) : sector == 1 ? vec3(x, 1, 0) : sector == 2 ? vec3(0, 1, x)
                 : sector == 3 ? vec3(0, x, 1) : sector == 4 ? vec3(x, 0, 1) : vec3(1, 0, x);
    return glm::u8vec3(55.0f + 200.0f * c);
}

std::vector<uint8_t> draw_vpl_overlay(const Image& image, float exposure, const ImageCamera& camera,
                                      const std::vector<Vpl>& vpls, const std::vector<uint32_t>& representatives,
                                      const std::vector<int32_t>& regions) {
    std::vector<uint8_t> rgb = to_srgb8(image, exposure);
    for (size_t p = 0; p < regions.size(); ++p)
        if (regions[p] >= 0) {
            const glm::u8vec3 c = region_colour(static_cast<uint32_t>(regions[p]));
            for (int k = 0; k < 3; ++k) rgb[3 * p + k] = static_cast<uint8_t>((rgb[3 * p + k] + c[k]) / 2);
        }
    auto put = [&](int x, int y, glm::u8vec3 c) {
        if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
        uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * image.width + x)];
        p[0] = c.r; p[1] = c.g; p[2] = c.b;
    };
    // Few VPLs read better as 3x3 dots; many as single pixels.
    const int radius = vpls.size() < 5000 ? 1 : 0;
    for (const Vpl& vpl : vpls)
        if (auto q = marker_position(camera, vpl)) {
            const int x = static_cast<int>(q->x), y = static_cast<int>(q->y);
            if (vpl.kind == Vpl::Kind::Directional) {
                // Suns: a diamond with a dark outline, to read on the border and on a bright sky.
                for (int dy = -3; dy <= 3; ++dy)
                    for (int dx = -3; dx <= 3; ++dx) {
                        const int r = std::abs(dx) + std::abs(dy);
                        if (r <= 2) put(x + dx, y + dy, level_colour(vpl.level));
                        else if (r == 3) put(x + dx, y + dy, {0, 0, 0});
                    }
                continue;
            }
            for (int dy = -radius; dy <= radius; ++dy)
                for (int dx = -radius; dx <= radius; ++dx) put(x + dx, y + dy, level_colour(vpl.level));
        }
    for (uint32_t j : representatives)
        if (auto q = marker_position(camera, vpls[j])) {
            const int x = static_cast<int>(q->x), y = static_cast<int>(q->y);
            for (int dy = -3; dy <= 3; ++dy)
                for (int dx = -3; dx <= 3; ++dx) {
                    const int r2 = dx * dx + dy * dy;
                    if (r2 >= 5 && r2 <= 10) put(x + dx, y + dy, {255, 255, 255});
                    else if (r2 <= 2) put(x + dx, y + dy, level_colour(vpls[j].level));
                }
        }
    return rgb;
}

}  // namespace mrcs
