#include "commands.h"

#include "mrcs/compare.h"
#include "mrcs/image_io.h"

#include <cstdio>
#include <iostream>
#include <memory>

namespace mrcs::cli {

namespace {

struct CompareArgs {
    std::string test, reference, error_map, error_exr;
    bool json = false;
};

int run_compare(const CompareArgs& args) {
    const Image test = read_image(args.test), reference = read_image(args.reference);
    if (test.width != reference.width || test.height != reference.height)
        throw Error(args.test + " is " + std::to_string(test.width) + "x" + std::to_string(test.height) + " but " +
                    args.reference + " is " + std::to_string(reference.width) + "x" + std::to_string(reference.height));
    const ErrorMetrics m = compare_images(test, reference);
    const Image error = abs_error_image(test, reference);
    double top = 0.0;
    if (!args.error_map.empty()) write_png(args.error_map, error.width, error.height, false_colour(error, &top));
    if (!args.error_exr.empty()) write_exr(args.error_exr, error);
    if (args.json) {
        nlohmann::json j = to_json(m);
        j["test"] = args.test;
        j["reference"] = args.reference;
        if (!args.error_map.empty()) j["error_map"] = {{"png", args.error_map}, {"top_of_scale", top}};
        std::cout << j.dump(2) << "\n";
    } else {
        std::printf("relative RMSE        %.6f (%.3f%%)\n", m.relative_rmse, 100.0 * m.relative_rmse);
        std::printf("mean relative error  %.6f\n", m.mean_relative_error);
        std::printf("max abs error        %.6g\n", m.max_abs_error);
        std::printf("mean (test)          %.6g %.6g %.6g\n", m.test_mean.x, m.test_mean.y, m.test_mean.z);
        std::printf("mean (reference)     %.6g %.6g %.6g\n", m.reference_mean.x, m.reference_mean.y, m.reference_mean.z);
        if (!args.error_map.empty())
            std::printf("error map            %s (top of colour scale: %.4g, summed over RGB)\n", args.error_map.c_str(), top);
    }
    return 0;
}

}  // namespace

Action add_compare_command(CLI::App& app) {
    auto args = std::make_shared<CompareArgs>();
    app.add_option("test", args->test, "image to judge (EXR or any format OpenImageIO reads)")->required();
    app.add_option("reference", args->reference, "reference image of the same size")->required();
    app.add_flag("--json", args->json, "print the metrics as JSON");
    app.add_option("--error-map", args->error_map,
                   "false-colour PNG of |test - ref| summed over RGB, the 99th percentile at the top of the scale");
    app.add_option("--error-exr", args->error_exr, "EXR of |test - ref| per channel");
    return [args] { return run_compare(*args); };
}

}  // namespace mrcs::cli
