#include "commands.h"

#include "mrcs/pipeline.h"
#include "mrcs/render_flags.h"
#include "mrcs/threading.h"

#include <cstdio>
#include <memory>

namespace mrcs::cli {

namespace {

// The one-paragraph summary of a render's report, on `out`.
void print_render_summary(const nlohmann::json& r, std::FILE* out) {
    const nlohmann::json& rays = r["shadow_rays"];
    const nlohmann::json& t = r["timings"];
    std::fprintf(out, "%s: %s %dx%d, %zu VPLs, %.4g shadow rays (rows %.4g, columns %.4g), %.1f Mrays/s\n",
                r["scene"].get<std::string>().c_str(), r["method"].get<std::string>().c_str(), r["width"].get<int>(),
                r["height"].get<int>(), r["vpls"].get<size_t>(), rays["total"].get<double>(), rays["rows"].get<double>(),
                rays["columns"].get<double>(), r["mrays_per_s"].get<double>());
    std::fprintf(out, "seconds: load %.2f, bvh %.2f, vpls %.2f, gather %.2f, rows %.2f, clustering %.2f, columns %.2f, "
                "total %.2f\n",
                t["load"].get<double>(), t["bvh"].get<double>(), t["vpls"].get<double>(), t["gather"].get<double>(),
                t["rows"].get<double>(),
                t["clustering"].get<double>(), t["columns"].get<double>(), t["total"].get<double>());
    if (r.value("ranks", 1) > 1)
        std::fprintf(out, "ranks: %d, %.2f s communicating, %.3g MB sent\n", r["ranks"].get<int>(),
                    r["communication"]["seconds"].get<double>(), r["communication"]["bytes_sent"].get<double>() * 1e-6);
    if (r.contains("error")) {
        const nlohmann::json& e = r["error"];
        // Against a sparse reference: +- the standard error over its pixel sample.
        const std::string se = e.contains("relative_rmse_se") && e["relative_rmse_se"].is_number()
                                   ? " +- " + std::to_string(100.0 * e["relative_rmse_se"].get<double>()) + "%"
                                   : "";
        std::fprintf(out, "against %s: relative RMSE %.4f%%%s over %zu pixels (%zu seeing an emitter left out)\n",
                    e["reference"].get<std::string>().c_str(), 100.0 * e["relative_rmse"].get<double>(), se.c_str(),
                    e["pixels_compared"].get<size_t>(), e["pixels_excluded"].get<size_t>());
    }
    const nlohmann::json& o = r["outputs"];
    std::fprintf(out, "wrote %s, %s, %s\n", o["exr"].get<std::string>().c_str(), o["png"].get<std::string>().c_str(),
                o["report"].get<std::string>().c_str());
}

}  // namespace

Action add_render_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    add_render_flags(app, *args);
    return [args] {
        ThreadScope threads(args->threads);
        RenderCache cache;
        const nlohmann::json report = run_render(args->settings, args->outputs, cache);
        // With --report -, standard output is the report's alone.
        if (Ranks::world().root()) print_render_summary(report, args->outputs.report == "-" ? stderr : stdout);
        return 0;
    };
}

}  // namespace mrcs::cli
