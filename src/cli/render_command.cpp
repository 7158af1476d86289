#include "commands.h"
#include "scene_options.h"

#include "mrcs/compare.h"
#include "mrcs/gather.h"
#include "mrcs/image_io.h"
#include "mrcs/npy.h"
#include "mrcs/overlay.h"
#include "mrcs/path_tracer.h"
#include "mrcs/threading.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

namespace mrcs::cli {

namespace {

struct RenderArgs {
    SceneArgs scene;
    VplArgs vpl;
    MrcsArgs mrcs;
    std::string output = "render.exr", png, report, overlay, rows_out, clusters_out, reference;
    std::string method = "full";
    int max_bounces = 1;
    int seeds = 1;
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

// Where the representatives lie: by the material of their surface, and by level.
nlohmann::json representative_summary(const Scene& scene, const std::vector<Vpl>& vpls, const MrcsResult& m) {
    std::map<std::string, int> by_material;
    std::vector<int> by_level;
    for (const Representative& r : m.representatives) {
        const Vpl& v = vpls[r.column];
        const std::string name = v.triangle == Vpl::kNoTriangle ? "(punctual light)"
                                                                 : scene.materials[scene.triangle_material[v.triangle]].name;
        ++by_material[name];
        if (by_level.size() <= v.level) by_level.resize(v.level + 1, 0);
        ++by_level[v.level];
    }
    return {{"per_material", by_material}, {"per_level", by_level}};
}

void write_mrcs_data(const RenderArgs& args, const MrcsResult& m) {
    if (!args.rows_out.empty()) {
        const Eigen::MatrixXf& R = m.matrix.R;
        // R as (blocks x VPLs x RGB), the layout of A.
        const size_t blocks = static_cast<size_t>(R.rows() / 3), n = static_cast<size_t>(R.cols());
        write_npy(args.rows_out, {blocks, n, 3}, [&](const auto& sink) {
            std::vector<float> row(3 * n);
            for (size_t b = 0; b < blocks; ++b) {
                for (size_t j = 0; j < n; ++j)
                    for (int c = 0; c < 3; ++c) row[3 * j + c] = R(3 * b + c, j);
                sink(row.data(), row.size());
            }
        });
    }
    if (!args.clusters_out.empty()) {
        std::vector<int64_t> cluster_of(m.norms.size(), -1);
        for (size_t k = 0; k < m.clustering.clusters.size(); ++k)
            for (uint32_t j : m.clustering.clusters[k]) cluster_of[j] = static_cast<int64_t>(k);
        nlohmann::json reps = nlohmann::json::array();
        for (const Representative& r : m.representatives)
            reps.push_back({{"vpl", r.column}, {"cluster", cluster_of[r.column]}, {"scale", r.scale}});
        write_json(args.clusters_out, {{"cluster_of_vpl", cluster_of},
                                       {"representatives", reps},
                                       {"row_pixels", m.matrix.pixels},
                                       {"column_norms", m.norms}});
    }
}

// K independent MRCS estimates on the same VPLs (mrcs seeds S..S+K-1, the first already rendered
// as `first`), each against the exact full render.
nlohmann::json seed_study(const RenderArgs& args, const LoadedScene& s, const std::vector<Vpl>& vpls,
                          const GatherPoints& g, const ShadingOptions& shading, const MrcsOptions& options,
                          const Image& first) {
    const int width = s.camera->width(), height = s.camera->height();
    Stopwatch time;
    const Image reference = args.reference.empty()
                                ? to_image(width, height, render_full(*s.tracer, g, vpls, shading).radiance, &g.emission)
                                : read_image(args.reference);
    if (reference.width != width || reference.height != height)
        throw Error(args.reference + ": the reference is " + std::to_string(reference.width) + "x" +
                    std::to_string(reference.height) + ", the render " + std::to_string(width) + "x" +
                    std::to_string(height));
    std::vector<double> errors{compare_images(first, reference).relative_rmse};
    std::vector<uint64_t> seeds{options.seed};
    for (int k = 1; k < args.seeds; ++k) {
        MrcsOptions o = options;
        o.seed = options.seed + static_cast<uint64_t>(k);
        const MrcsResult m = render_mrcs(*s.tracer, g, vpls, o, shading.clamp_distance, false);
        errors.push_back(compare_images(to_image(width, height, m.render.radiance, &g.emission), reference).relative_rmse);
        seeds.push_back(o.seed);
    }
    double mean = 0.0, var = 0.0;
    for (double e : errors) mean += e / errors.size();
    for (double e : errors) var += (e - mean) * (e - mean) / std::max<size_t>(1, errors.size() - 1);
    std::printf("relative RMSE over %d MRCS seeds: %.4f +- %.4f\n", args.seeds, mean, std::sqrt(var));
    return {{"mrcs_seeds", seeds}, {"relative_rmse", errors}, {"mean", mean}, {"std", std::sqrt(var)},
            {"seconds", time.seconds()}};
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
    std::vector<uint32_t> marked;  // representatives, for the overlay
    nlohmann::json report = {{"scene", args.scene.scene}, {"width", width}, {"height", height}, {"method", args.method},
                             {"parameters", parameters_json(args.scene, args.vpl)}};
    if (args.seeds > 1 && args.method != "mrcs") throw Error("--seeds needs --method mrcs");
    if (!args.reference.empty() && args.seeds < 2) throw Error("--reference goes with --seeds K (K >= 2)");
    if (args.aovs && args.method == "path") throw Error("--aovs is not available with --method path");

    if (args.method == "path") {
        report["parameters"]["max_bounces"] = args.max_bounces;
        PathTracerOptions pt{args.scene.spp, args.max_bounces, args.scene.seed};
        Stopwatch render;
        PathTracerResult r = render_path_traced(*s.tracer, *s.camera, pt);
        timings.columns = render.seconds();
        rays.columns = r.rays;
        image = to_image(width, height, r.radiance);
    } else {
        Stopwatch vpl_time;
        vpls = generate_vpls(*s.tracer, resolve_vpl_options(args.vpl, args.scene.seed));
        timings.vpls = vpl_time.seconds();
        const GatherPoints g = make_gather_points(*s.tracer, *s.camera, args.scene.spp, args.scene.seed);
        const ShadingOptions shading = shading_options(args.vpl, s);
        if (args.aovs) layers = aov_layers(g);
        if (args.method == "full") {
            Stopwatch render;
            FullRenderResult r = render_full(*s.tracer, g, vpls.vpls, shading);
            timings.columns = render.seconds();
            rays.columns = r.shadow_rays;
            image = to_image(width, height, r.radiance, &g.emission);
        } else {
            const MrcsOptions options = resolve_mrcs_options(args.mrcs, args.scene.seed);
            report["parameters"].update(parameters_json(args.mrcs, options));
            const MrcsResult m = render_mrcs(*s.tracer, g, vpls.vpls, options, shading.clamp_distance);
            timings.rows = m.rows_seconds;
            timings.clustering = m.clustering_seconds;
            timings.columns = m.columns_seconds;
            rays.rows = m.matrix.shadow_rays;
            rays.columns = m.render.shadow_rays;
            image = to_image(width, height, m.render.radiance, &g.emission);
            for (const Representative& r : m.representatives) marked.push_back(r.column);
            report["mrcs"] = {{"rows", m.matrix.pixels.size()},
                              {"columns", m.representatives.size()},
                              {"clusters", {{"phase1", m.clustering.phase1_clusters},
                                            {"phase2", m.clustering.phase2_clusters},
                                            {"total", m.clustering.clusters.size()}}},
                              {"dropped_columns", m.clustering.dropped_columns},
                              {"row_pixels_per_block", m.matrix.pixels.empty() ? 0 : m.matrix.pixels[0].size()},
                              {"representatives", representative_summary(s.scene, vpls.vpls, m)}};
            write_mrcs_data(args, m);
            if (args.seeds > 1) report["seeds"] = seed_study(args, s, vpls.vpls, g, shading, options, image);
        }
    }
    if (!image.all_finite()) throw Error("internal: the image has NaN or infinite pixels; nothing written");

    write_exr(args.output, image, layers);
    const std::string png = args.png.empty() ? sibling(args.output, ".png") : args.png;
    write_preview_png(png, image, args.exposure);
    if (!args.overlay.empty())
        write_png(args.overlay, width, height, draw_vpl_overlay(image, args.exposure, *s.camera, vpls.vpls, marked));
    timings.total = total.seconds();

    report["seed"] = args.scene.seed;
    report["threads"] = threads.threads();
    report["vpls"] = vpls.vpls.size();
    report["vpls_per_level"] = vpls.per_level;
    report["shadow_rays"] = rays.to_json();
    report["timings"] = timings.to_json();
    report["mrays_per_s"] = mrays_per_second(rays, timings);
    const dvec3 mean = image.mean();
    report["mean_radiance"] = {mean.x, mean.y, mean.z};
    report["outputs"] = {{"exr", args.output}, {"png", png}};
    if (!args.overlay.empty()) report["outputs"]["overlay"] = args.overlay;
    const std::string report_path = args.report.empty() ? sibling(args.output, ".json") : args.report;
    write_json(report_path, report);

    std::printf("%s: %s %dx%d, %zu VPLs, %.4g shadow rays (rows %.4g, columns %.4g), %.1f Mrays/s\n",
                s.scene.name.c_str(), args.method.c_str(), width, height, vpls.vpls.size(),
                static_cast<double>(rays.rows + rays.columns), static_cast<double>(rays.rows),
                static_cast<double>(rays.columns), mrays_per_second(rays, timings));
    std::printf("seconds: load %.2f, bvh %.2f, vpls %.2f, rows %.2f, clustering %.2f, columns %.2f, total %.2f\n",
                timings.load, timings.bvh, timings.vpls, timings.rows, timings.clustering, timings.columns, timings.total);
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
    app.add_option("--overlay", args->overlay,
                   "PNG of the VPLs drawn over the preview, coloured by level (yellow 0, cyan 1, magenta 2, orange 3+), "
                   "MRCS representatives ringed in white");
    app.add_option("--method", args->method,
                   "full = every pixel against every VPL (the ground truth); mrcs = Matrix Row-Column Sampling; "
                   "path = unbiased diffuse path tracer")
        ->check(CLI::IsMember({"full", "mrcs", "path"}))->capture_default_str();
    add_vpl_flags(app, args->vpl);
    add_mrcs_flags(app, args->mrcs);
    app.add_option("--seeds", args->seeds,
                   "MRCS: render K estimates (mrcs seeds S..S+K-1) on the same VPLs and report the relative RMSE "
                   "of each against the full render, with mean and std")
        ->check(CLI::Range(1, 100000))->capture_default_str();
    app.add_option("--reference", args->reference,
                   "--seeds: the full render to measure against (an EXR of the same scene and flags), instead of "
                   "rendering it again");
    app.add_option("--rows-out", args->rows_out, "MRCS: write the reduced matrix R as .npy (blocks x VPLs x RGB, float32)");
    app.add_option("--clusters-out", args->clusters_out,
                   "MRCS: write the cluster of every VPL, the representatives and the row pixels as JSON");
    app.add_option("--max-bounces", args->max_bounces,
                   "--method path: diffuse bounces after the first hit (1 = the transport of --levels 1)")
        ->check(CLI::Range(0, 64))->capture_default_str();
    app.add_option("--exposure", args->exposure, "exposure of the PNG previews in stops (2^E scale)")
        ->capture_default_str();
    app.add_flag("--aovs", args->aovs, "add albedo, normal and depth layers to the EXR (not with --method path)");
    return [args] { return run_render(*args); };
}

}  // namespace mrcs::cli
