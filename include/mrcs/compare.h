// Error of an image against a reference (docs/DESIGN.md section 5), measured on the light that VPLs
// carry: pixels that see an emitter directly are the same in every method and are left out.
#pragma once

#include "mrcs/image.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mrcs {

struct ErrorMetrics {
    double relative_rmse = 0.0;        // sqrt(sum (x-y)^2 / sum y^2), compared pixels and channels
    double relmse = 0.0;               // mean over compared pixels and channels of (x-y)^2 / (y^2 + 0.01)
    double mean_relative_error = 0.0;  // mean over pixels of sum_c |x-y| / sum_c |y|, skipping pixels
                                       // whose sum_c |y| is below 1e-3 of its mean (near-black)
    double max_abs_error = 0.0;        // largest |x-y| of any channel
    dvec3 mean_test{0.0}, mean_reference{0.0};  // over the compared pixels
    // Of the pixels selected (every pixel without a selection): those compared, those left out
    // because either image sees an emitter there, and (allowed) those left out because either holds
    // a NaN or an infinity there; the three add up to the pixels selected.
    size_t pixels_compared = 0, pixels_excluded = 0, pixels_nonfinite = 0;
    // When the selection is a sample of the image (a sparse reference's sampled layer, docs/DESIGN.md
    // section 15): its size and each metric's standard error over it, the sample taken as simple
    // random (conservative for a stratified one); NaN with fewer than two pixels compared.
    struct SampleErrors {
        size_t pixels_sampled = 0;
        double relative_rmse_se = 0.0, relmse_se = 0.0, mean_relative_error_se = 0.0;
    };
    std::optional<SampleErrors> sample;
};

// Which pixels compare_images compares; the common ones first: compare_images(test, ref, {&emission})
// leaves out the pixels where the reference sees an emitter.
struct CompareOptions {
    // A pixel is left out where the reference's emission layer, or the test's, is non-zero: a
    // render at several samples a pixel sees part of an emitter where a 1-spp reference sees none.
    const Image* reference_emission = nullptr;
    // Given (an RGB image of the same size), only the pixels where any of its channels is non-zero
    // are compared; with pixels_are_a_sample they stand for the whole image (a sparse reference's)
    // and the metrics add `sample`.
    const Image* pixels = nullptr;
    bool pixels_are_a_sample = false;
    const Image* test_emission = nullptr;
    // A NaN or infinity in either image is an Error naming the image and counting its pixels;
    // allowed, those pixels are counted (pixels_nonfinite) and left out.
    bool allow_nonfinite = false;
};

// The metrics over the pixels the options leave: an Error when there are none.
ErrorMetrics compare_images(const Image& test, const Image& reference, const CompareOptions& options = {});
nlohmann::json to_json(const ErrorMetrics& m);
// Per pixel (row-major), the relative error that mean_relative_error averages, sum_c |x-y| / sum_c |y|:
// NaN where compare_images would not compare the pixel or its reference is near-black. The study
// report's error map (docs/DESIGN.md section 19); the same checks and Errors as compare_images.
std::vector<float> relative_error_map(const Image& test, const Image& reference, const CompareOptions& options = {});

// How a render or a file is measured against a reference (docs/DESIGN.md section 5).
struct MeasureOptions {
    bool include_emitters = false;  // every pixel: neither image's emission layer leaves any out
    bool allow_nonfinite = false;   // NaN and infinite pixels counted and left out, not an Error
};

// A reference to measure a render against: its image, unless emitters are included its emission
// layer, and a sparse reference's sampled layer (docs/DESIGN.md section 15).
struct Reference {
    Image image;
    std::optional<Image> emission, sampled;
    MeasureOptions options;
    // The error of `test` (of the reference's size): on the sampled pixels as a sample of the image
    // if there are some, else on every pixel; unless emitters are included, the pixels where the
    // reference's or the test's emission layer (test_emission, when given) sees an emitter left out.
    ErrorMetrics measure(const Image& test, const Image* test_emission = nullptr) const;
};
// An Error for a file whose pixels are not floating point (docs/DESIGN.md section 5).
Reference read_reference(const std::string& path, const MeasureOptions& options);
// The same, an Error unless it is width x height.
Reference read_reference(const std::string& path, const MeasureOptions& options, int width, int height);

// Compares two image files (floating point both) as Reference::measure does, each file's emission
// layer leaving pixels out; *masked says whether either had one to do so (none with
// include_emitters).
ErrorMetrics compare_files(const std::string& test, const std::string& reference, const MeasureOptions& options,
                           bool* masked = nullptr);

// |x - y| per pixel and channel.
Image abs_error_image(const Image& test, const Image& reference);

}  // namespace mrcs
