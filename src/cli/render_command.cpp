#include "commands.h"
#include "scene_options.h"

#include "mrcs/gather.h"
#include "mrcs/image_io.h"
#include "mrcs/overlay.h"
#include "mrcs/path_tracer.h"
#include "mrcs/threading.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace mrcs::cli {

namespace {

struct RenderArgs {
    SceneArgs scene;
    VplArgs vpl;
    std::string output = "render.exr", png, report, overlay;
    std::string method = "full";
    int max_bounces = 1;
    float exposure = 0.0f;
    bool aovs = false;
};

std::string sibling(const std::string& path, const std::string& extension) {
    return std::filesystem::path(path).replace_extension(extension).string();
}

std::vector<ImageLayer> aov_layers(const GatherPoints& g) {
    ImageLayer albedo{"albedo", 3, {}}, normal{"normal", 3, {}}, depth{"depth", 1, {}};
    for (size_t p = 0; p < g.albedo.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            albedo.data.push_back(g.albedo[p][c]);
            normal.data.push_back(g.normal[p][c]);
        }
        depth.data.push_back(g.depth[p]);
    }
    return {albedo, normal, depth};
}

int run_render(const RenderArgs& args) {
    Stopwatch total;
    ThreadScope threads(args.scene.threads);
    Timings timings;
    LoadedScene s = load_scene(args.scene, timings);
    const int width = s.camera->width(), height = s.camera->height();
    ShadowRayCounts rays;
    VplSet vpls;
    Image image;
    std::vector<ImageLayer> layers;

    if (args.method == "path") {
        PathTracerOptions pt{args.scene.spp, args.max_bounces, args.scene.seed};
        Stopwatch render;
        PathTracerResult r = render_path_traced(*s.tracer, *s.camera, pt);
        timings.columns = render.seconds();
        rays.columns = r.rays;
        image = to_image(width, height, r.radiance);
    } else if (args.method == "full") {
        Stopwatch vpl_time;
        vpls = generate_vpls(*s.tracer, resolve_vpl_options(args.vpl, args.scene.seed));
        timings.vpls = vpl_time.seconds();
        Stopwatch render;
        const GatherPoints g = make_gather_points(*s.tracer, *s.camera, args.scene.spp, args.scene.seed);
        FullRenderResult r = render_full(*s.tracer, g, vpls.vpls, shading_options(args.vpl, s));
        timings.columns = render.seconds();
        rays.columns = r.shadow_rays;
        image = to_image(width, height, r.radiance, &g.emission);
        if (args.aovs) layers = aov_layers(g);
    } else {
        throw Error("--method " + args.method + " is not implemented");
    }
    if (!image.all_finite()) throw Error("internal: the image has NaN or infinite pixels; nothing written");

    write_exr(args.output, image, layers);
    const std::string png = args.png.empty() ? sibling(args.output, ".png") : args.png;
    write_preview_png(png, image, args.exposure);
    if (!args.overlay.empty())
        write_png(args.overlay, width, height, draw_vpl_overlay(image, args.exposure, *s.camera, vpls.vpls));
    timings.total = total.seconds();

    nlohmann::json report = {
        {"scene", args.scene.scene},
        {"width", width},
        {"height", height},
        {"method", args.method},
        {"parameters", parameters_json(args.scene, args.vpl)},
        {"seed", args.scene.seed},
        {"threads", threads.threads()},
        {"vpls", vpls.vpls.size()},
        {"vpls_per_level", vpls.per_level},
        {"shadow_rays", rays.to_json()},
        {"timings", timings.to_json()},
        {"mrays_per_s", mrays_per_second(rays, timings)},
        {"outputs", {{"exr", args.output}, {"png", png}}},
        {"mean_radiance", {image.mean().x, image.mean().y, image.mean().z}},
    };
    if (args.method == "path") report["parameters"]["max_bounces"] = args.max_bounces;
    if (!args.overlay.empty()) report["outputs"]["overlay"] = args.overlay;
    const std::string report_path = args.report.empty() ? sibling(args.output, ".json") : args.report;
    write_json(report_path, report);

    std::printf("%s: %s %dx%d, %zu VPLs, %.3g shadow rays in %.2f s (%.1f Mrays/s), total %.2f s\n",
                s.scene.name.c_str(), args.method.c_str(), width, height, vpls.vpls.size(),
                static_cast<double>(rays.rows + rays.columns), timings.rows + timings.columns,
                mrays_per_second(rays, timings), timings.total);
    std::printf("wrote %s, %s, %s\n", args.output.c_str(), png.c_str(), report_path.c_str());
    return 0;
}

}  // namespace

Action add_render_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    add_scene_flags(app, args->scene);
    app.add_option("-o,--output", args->output, "32-bit float EXR to write (atomically)")->capture_default_str();
    app.add_option("--png", args->png, "PNG preview (default: the EXR's name with .png)");
    app.add_option("--report", args->report, "JSON report (default: the EXR's name with .json)");
    app.add_option("--overlay", args->overlay, "PNG of the VPLs drawn over the preview, coloured by level");
    app.add_option("--method", args->method,
                   "full = every pixel against every VPL (the ground truth); path = unbiased diffuse path tracer")
        ->check(CLI::IsMember({"full", "path"}))->capture_default_str();
    add_vpl_flags(app, args->vpl);
    app.add_option("--max-bounces", args->max_bounces,
                   "--method path: diffuse bounces after the first hit (1 = the transport of --levels 1)")
        ->check(CLI::Range(0, 64))->capture_default_str();
    app.add_option("--exposure", args->exposure, "exposure of the PNG previews in stops (2^E scale)")
        ->capture_default_str();
    app.add_flag("--aovs", args->aovs, "add albedo, normal and depth layers to the EXR (--method full)");
    return [args] { return run_render(*args); };
}

}  // namespace mrcs::cli
