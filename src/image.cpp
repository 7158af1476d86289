#include "mrcs/image.h"

namespace mrcs {

bool Image::all_finite() const {
    for (const Color& c : pixels)
        if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b)) return false;
    return true;
}

dvec3 Image::mean() const {
    dvec3 sum(0.0);
    for (const Color& c : pixels) sum += dvec3(c);
    return pixels.empty() ? sum : sum / static_cast<double>(pixels.size());
}

Image to_image(int width, int height, const std::vector<dvec3>& radiance, const std::vector<Color>* emission) {
    Image image(width, height);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        dvec3 v = radiance[i];
        if (emission) v += dvec3((*emission)[i]);
        image.pixels[i] = Color(v);
    }
    return image;
}

std::vector<uint8_t> to_srgb8(const Image& image, float exposure) {
    const float scale = std::exp2(exposure);
    std::vector<uint8_t> out(image.pixels.size() * 3);
    for (size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            float v = glm::clamp(image.pixels[i][c] * scale, 0.0f, 1.0f);
            v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
            out[3 * i + c] = static_cast<uint8_t>(std::lround(v * 255.0f));
        }
    return out;
}

}  // namespace mrcs
