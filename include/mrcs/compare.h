// Error of an image against a reference (docs/DESIGN.md section 5), measured on the light that VPLs
// carry: pixels that see an emitter directly are the same in every method and are left out.
#pragma once

#include "mrcs/image.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace mrcs {

struct ErrorMetrics {
    double relative_rmse = 0.0;        // sqrt(sum (x-y)^2 / sum y^2), compared pixels and channels
    double relmse = 0.0;               // mean over compared pixels and channels of (x-y)^2 / (y^2 + 0.01)
    double mean_relative_error = 0.0;  // mean over pixels of sum_c |x-y| / sum_c |y|, skipping pixels
                                       // whose sum_c |y| is below 1e-3 of its mean (near-black)
    double max_abs_error = 0.0;        // largest |x-y| of any channel
    dvec3 mean_test{0.0}, mean_reference{0.0};  // over the compared pixels
    // Of the pixels selected (every pixel without a selection): those compared, and those left out
    // because they see an emitter; the two add up to the pixels selected.
    size_t pixels_compared = 0, pixels_excluded = 0;
    // When the selection is a sample of the image (a sparse reference's sampled layer, docs/DESIGN.md
    // section 15): its size and each metric's standard error over it, the sample taken as simple
    // random (conservative for a stratified one); NaN with fewer than two pixels compared.
    struct SampleErrors {
        size_t pixels_sampled = 0;
        double relative_rmse_se = 0.0, relmse_se = 0.0, mean_relative_error_se = 0.0;
    };
    std::optional<SampleErrors> sample;
};

// Compares the pixels selected: every pixel, or given `pixels` (an RGB image of the same size) those
// where any of its channels is non-zero. Of those, given the reference's emission layer, the
// pixels where it is non-zero are left out. With pixels_are_a_sample the selected pixels stand for
// the whole image (a sparse reference's): the metrics add `sample`.
ErrorMetrics compare_images(const Image& test, const Image& reference, const Image* reference_emission = nullptr,
                            const Image* pixels = nullptr, bool pixels_are_a_sample = false);
nlohmann::json to_json(const ErrorMetrics& m);

// A reference to measure a render against: its image, unless emitters are included its emission
// layer, and a sparse reference's sampled layer (docs/DESIGN.md section 15).
struct Reference {
    Image image;
    std::optional<Image> emission, sampled;
    // The error of `test` (of the reference's size): on the sampled pixels as a sample of the image
    // if there are some, else on every pixel; given the emission layer, emitter pixels left out.
    ErrorMetrics measure(const Image& test) const;
};
Reference read_reference(const std::string& path, bool include_emitters);
// The same, an Error unless it is width x height.
Reference read_reference(const std::string& path, bool include_emitters, int width, int height);

// Compares two image files as Reference::measure does; *masked says whether the reference had an
// emission layer to leave emitter pixels out by (none with include_emitters).
ErrorMetrics compare_files(const std::string& test, const std::string& reference, bool include_emitters,
                           bool* masked = nullptr);

// |x - y| per pixel and channel.
Image abs_error_image(const Image& test, const Image& reference);
// False-colour PNG pixels of the per-pixel error (sum of channels), scaled so the 99th
// percentile is the top of the colour map; returns that scale in *top.
std::vector<uint8_t> false_colour(const Image& error, double* top = nullptr);

}  // namespace mrcs
