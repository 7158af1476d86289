#include "mrcs/false_colour.h"

#include "mrcs/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mrcs {

namespace {

float pixel_value(const Color& c) { return c.r + c.g + c.b; }

// A 3 x 5 pixel font for the scale's numbers: rows top down, 3 bits each (bit 2 = left).
uint16_t glyph(char c) {
    constexpr uint16_t kDigits[10] = {075557, 022222, 071747, 071717, 055711, 074717, 074757, 071111, 075757, 075717};
    if (c >= '0' && c <= '9') return kDigits[c - '0'];
    switch (c) {
    case '.': return 000002;
    case '-': return 000700;
    case '+': return 002720;
    case 'e': return 025743;
    default: return 0;
    }
}

void draw_text(std::vector<uint8_t>& rgb, int width, int x0, int y0, const std::string& text) {
    for (size_t c = 0; c < text.size(); ++c)
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if ((glyph(text[c]) >> (3 * (4 - row) + (2 - col))) & 1) {
                    const int x = x0 + static_cast<int>(4 * c) + col, y = y0 + row;
                    if (x >= 0 && x < width) std::fill_n(&rgb[3 * (static_cast<size_t>(y) * width + x)], 3, uint8_t(255));
                }
}

std::string label(double v) {
    char text[32];
    if (v == std::floor(v) && v < 1e7) std::snprintf(text, sizeof text, "%.0f", v);
    else std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

}  // namespace

double percentile_99(const Image& values) {
    std::vector<float> v;
    for (const Color& c : values.pixels)
        if (std::isfinite(pixel_value(c))) v.push_back(pixel_value(c));
    if (v.empty()) return 0.0;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k] > 0.0f ? v[k] : *std::max_element(v.begin(), v.end());
}

std::vector<uint8_t> false_colour(const Image& values, double top) {
    // Stops of a perceptually ordered map (black, purple, red, orange, yellow-white).
    static const float stops[5][3] = {{0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
    std::vector<uint8_t> out(values.pixels.size() * 3);
    for (size_t i = 0; i < values.pixels.size(); ++i) {
        const float v = pixel_value(values.pixels[i]);
        const float t = !std::isfinite(v) ? 4.0f
                        : top > 0.0       ? glm::clamp(static_cast<float>(v / top), 0.0f, 1.0f) * 4.0f
                                          : 0.0f;
        const int k = std::min(3, static_cast<int>(t));
        const float f = t - k;
        for (int c = 0; c < 3; ++c)
            out[3 * i + c] = static_cast<uint8_t>(std::lround(stops[k][c] * (1 - f) + stops[k + 1][c] * f));
    }
    return out;
}

void write_false_colour_map(const std::string& path, const Image& values, double top) {
    const std::string right = label(top);
    const int width = std::max({values.width, 24, 4 * static_cast<int>(right.size()) + 6});
    const int height = values.height + kScaleBarRows + kScaleLabelRows;
    // The map and the bar in one image, coloured in one call: one scale for both.
    Image all(width, height);
    for (int y = 0; y < values.height; ++y)
        for (int x = 0; x < values.width; ++x) all.at(x, y) = values.at(x, y);
    for (int y = values.height; y < values.height + kScaleBarRows; ++y)
        for (int x = 0; x < width; ++x) all.at(x, y).r = static_cast<float>(top * x / (width - 1));
    std::vector<uint8_t> rgb = false_colour(all, top);
    std::fill(rgb.begin() + 3 * static_cast<size_t>(width) * (values.height + kScaleBarRows), rgb.end(), uint8_t(0));
    const int labels = values.height + kScaleBarRows + 1;
    draw_text(rgb, width, 1, labels, "0");
    draw_text(rgb, width, width - 4 * static_cast<int>(right.size()), labels, right);
    write_atomically(path, [&](const std::string& tmp) { write_png(tmp, width, height, rgb); });
}

}  // namespace mrcs
