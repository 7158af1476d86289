// Error of an image against a reference (DESIGN.md section 5).
#pragma once

#include "mrcs/image.h"

#include <nlohmann/json.hpp>

namespace mrcs {

struct ErrorMetrics {
    double relative_rmse = 0.0;        // sqrt(sum (x-y)^2 / sum y^2), pixels and channels
    double rmse = 0.0;
    double mean_relative_error = 0.0;  // mean over pixels of sum_c |x-y| / sum_c |y|, skipping pixels
                                       // whose sum_c |y| is below 1e-3 of its mean (near-black)
    double max_abs_error = 0.0;        // largest |x-y| of any channel
    dvec3 test_mean{0.0}, reference_mean{0.0};
    size_t pixels = 0;
};

ErrorMetrics compare_images(const Image& test, const Image& reference);
nlohmann::json to_json(const ErrorMetrics& m);

// |x - y| per pixel and channel.
Image abs_error_image(const Image& test, const Image& reference);
// False-colour PNG pixels of the per-pixel error (sum of channels), scaled so the 99th
// percentile is the top of the colour map; returns that scale in *top.
std::vector<uint8_t> false_colour(const Image& error, double* top = nullptr);

}  // namespace mrcs
