#include "mrcs/compare.h"

#include <algorithm>

namespace mrcs {

namespace {

void check_sizes(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " against " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
}

}  // namespace

ErrorMetrics compare_images(const Image& test, const Image& reference) {
    check_sizes(test, reference);
    ErrorMetrics m;
    m.pixels = test.pixels.size();
    // Near-black reference pixels would make the relative error meaningless: skip those below
    // 1e-3 of the mean reference.
    double mean_l1 = 0.0;
    for (const Color& c : reference.pixels) mean_l1 += (std::abs(c.r) + std::abs(c.g) + std::abs(c.b)) / reference.pixels.size();
    const double floor_l1 = 1e-3 * mean_l1;
    double sq = 0.0, ref_sq = 0.0, rel_sum = 0.0;
    size_t rel_count = 0;
    for (size_t i = 0; i < test.pixels.size(); ++i) {
        const dvec3 x(test.pixels[i]), y(reference.pixels[i]);
        const dvec3 e = x - y;
        sq += glm::dot(e, e);
        ref_sq += glm::dot(y, y);
        const dvec3 ae = glm::abs(e);
        m.max_abs_error = std::max({m.max_abs_error, ae.x, ae.y, ae.z});
        const double ref_l1 = std::abs(y.x) + std::abs(y.y) + std::abs(y.z);
        if (ref_l1 > floor_l1 && ref_l1 > 0.0) {
            rel_sum += (ae.x + ae.y + ae.z) / ref_l1;
            ++rel_count;
        }
    }
    m.rmse = m.pixels ? std::sqrt(sq / (3.0 * m.pixels)) : 0.0;
    m.relative_rmse = ref_sq > 0.0 ? std::sqrt(sq / ref_sq) : (sq > 0.0 ? INFINITY : 0.0);
    m.mean_relative_error = rel_count ? rel_sum / rel_count : 0.0;
    m.test_mean = test.mean();
    m.reference_mean = reference.mean();
    return m;
}

nlohmann::json to_json(const ErrorMetrics& m) {
    return {{"relative_rmse", m.relative_rmse},
            {"rmse", m.rmse},
            {"mean_relative_error", m.mean_relative_error},
            {"max_abs_error", m.max_abs_error},
            {"test_mean", {m.test_mean.x, m.test_mean.y, m.test_mean.z}},
            {"reference_mean", {m.reference_mean.x, m.reference_mean.y, m.reference_mean.z}},
            {"pixels", m.pixels}};
}

Image abs_error_image(const Image& test, const Image& reference) {
    check_sizes(test, reference);
    Image e(test.width, test.height);
    for (size_t i = 0; i < e.pixels.size(); ++i) e.pixels[i] = glm::abs(test.pixels[i] - reference.pixels[i]);
    return e;
}

std::vector<uint8_t> false_colour(const Image& error, double* top) {
    std::vector<float> v(error.pixels.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = error.pixels[i].r + error.pixels[i].g + error.pixels[i].b;
    std::vector<float> sorted = v;
    double scale = 0.0;
    if (!sorted.empty()) {
        const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(0.99 * sorted.size()));
        std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
        scale = sorted[k] > 0.0f ? sorted[k] : *std::max_element(v.begin(), v.end());
    }
    if (top) *top = scale;
    // Stops of a perceptually ordered map (black, purple, red, orange, yellow-white).
    static const float stops[5][3] = {{0, 0, 4}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};
    std::vector<uint8_t> out(v.size() * 3);
    for (size_t i = 0; i < v.size(); ++i) {
        const float t = scale > 0.0 ? glm::clamp(static_cast<float>(v[i] / scale), 0.0f, 1.0f) * 4.0f : 0.0f;
        const int k = std::min(3, static_cast<int>(t));
        const float f = t - k;
        for (int c = 0; c < 3; ++c) out[3 * i + c] = static_cast<uint8_t>(std::lround(stops[k][c] * (1 - f) + stops[k + 1][c] * f));
    }
    return out;
}

}  // namespace mrcs
