#include "commands.h"

#include "mrcs/compare.h"
#include "mrcs/false_colour.h"
#include "mrcs/image_io.h"

#include <cstdio>
#include <iostream>
#include <memory>

namespace mrcs::cli {

namespace {

struct CompareArgs {
    std::string test, reference, error_map, error_exr;
    bool json = false;
    MeasureOptions measure;
};

int run_compare(const CompareArgs& args) {
    bool masked = false;
    const ErrorMetrics m = compare_files(args.test, args.reference, args.measure, &masked);
    double top = 0.0;
    if (!args.error_map.empty() || !args.error_exr.empty()) {  // only then are the images read again
        const Image error = abs_error_image(read_image(args.test), read_image(args.reference));
        top = percentile_99(error);
        if (!args.error_map.empty()) write_false_colour_map(args.error_map, error, top);
        if (!args.error_exr.empty()) write_exr(args.error_exr, error);
    }
    const char* which = args.measure.include_emitters ? "every pixel (--include-emitters)"
                        : masked ? "pixels where neither image sees an emitter (their emission layers)"
                                 : "every pixel: neither image has an emission layer";
    // Against a sparse reference: the metric +- its standard error over the pixel sample.
    auto with_se = [&](double se) { return m.sample ? " +- " + std::to_string(se) : std::string(); };
    if (args.json) {
        nlohmann::json j = to_json(m);
        j["test"] = args.test;
        j["reference"] = args.reference;
        j["emitters_excluded"] = masked;
        if (!args.error_map.empty()) j["error_map"] = {{"png", args.error_map}, {"top_of_scale", top}};
        std::cout << j.dump(2) << "\n";
    } else {
        if (m.sample)
            std::printf("sampled              %zu pixels (the reference's sampled layer); errors +- their standard "
                        "error over that sample\n",
                        m.sample->pixels_sampled);
        std::printf("compared             %zu pixels, %zu left out: %s\n", m.pixels_compared, m.pixels_excluded, which);
        if (m.pixels_nonfinite)
            std::printf("non-finite           %zu pixels NaN or infinite in either image, left out (--allow-nonfinite)\n",
                        m.pixels_nonfinite);
        std::printf("relative RMSE        %.6f%s (%.3f%%)\n", m.relative_rmse,
                    with_se(m.sample ? m.sample->relative_rmse_se : 0.0).c_str(), 100.0 * m.relative_rmse);
        std::printf("relMSE               %.6g%s\n", m.relmse, with_se(m.sample ? m.sample->relmse_se : 0.0).c_str());
        std::printf("mean relative error  %.6f%s\n", m.mean_relative_error,
                    with_se(m.sample ? m.sample->mean_relative_error_se : 0.0).c_str());
        std::printf("max abs error        %.6g\n", m.max_abs_error);
        std::printf("mean (test)          %.6g %.6g %.6g\n", m.mean_test.x, m.mean_test.y, m.mean_test.z);
        std::printf("mean (reference)     %.6g %.6g %.6g\n", m.mean_reference.x, m.mean_reference.y, m.mean_reference.z);
        if (!args.error_map.empty())
            std::printf("error map            %s (top of colour scale: %.4g, summed over RGB)\n", args.error_map.c_str(), top);
    }
    return 0;
}

}  // namespace

Action add_compare_command(CLI::App& app) {
    auto args = std::make_shared<CompareArgs>();
    app.add_option("test", args->test, "image to judge: float pixels (EXR, HDR, float TIFF), not PNG")->required();
    app.add_option("reference", args->reference, "reference image of the same size")->required();
    app.add_flag("--json", args->json, "print the metrics as JSON");
    app.add_flag("--include-emitters", args->measure.include_emitters,
                 "measure every pixel; by default the pixels where either image's emission layer is non-zero "
                 "(they see a light directly and are the same in every method) are left out. Against a sparse "
                 "reference (one with a `sampled` layer: mrcs render --method path --pixels N) only its sampled "
                 "pixels are compared, and each metric gets its standard error over that sample (*_se)");
    app.add_flag("--allow-nonfinite", args->measure.allow_nonfinite,
                 "count the pixels that are NaN or infinite in either image and leave them out (by default an error)");
    app.add_option("--error-map", args->error_map,
                   "false-colour PNG of |test - ref| summed over RGB, the 99th percentile at the top of the scale, "
                   "with a scale bar under it from 0 to that top");
    app.add_option("--error-exr", args->error_exr, "EXR of |test - ref| per channel");
    return [args] { return run_compare(*args); };
}

}  // namespace mrcs::cli
