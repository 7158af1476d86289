// A float RGB image and the few operations on it that the renderers and tools need.
#pragma once

#include "mrcs/common.h"

#include <utility>
#include <vector>

namespace mrcs {

struct Image {
    int width = 0, height = 0;
    std::vector<Color> pixels;  // row-major, top row first

    Image() = default;
    Image(int w, int h, Color fill = Color(0.0f)) : width(w), height(h), pixels(static_cast<size_t>(w) * h, fill) {}
    Image(int w, int h, std::vector<Color> p) : width(w), height(h), pixels(std::move(p)) {}
    Color& at(int x, int y) { return pixels[static_cast<size_t>(y) * width + x]; }
    const Color& at(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
    bool all_finite() const;
    dvec3 mean() const;
};

// The image of per-pixel sums: emission plus light, rounded to float once at the end.
Image to_image(int width, int height, const std::vector<dvec3>& radiance, const std::vector<Color>* emission = nullptr);

// 8-bit sRGB preview of linear radiance scaled by 2^exposure, clamped.
std::vector<uint8_t> to_srgb8(const Image& image, float exposure);

}  // namespace mrcs
