#include "mrcs/overlay.h"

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

std::vector<uint8_t> draw_vpl_overlay(const Image& image, float exposure, const ImageCamera& camera,
                                      const std::vector<Vpl>& vpls, const std::vector<uint32_t>& representatives) {
    std::vector<uint8_t> rgb = to_srgb8(image, exposure);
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
