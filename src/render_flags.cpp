#include "render_flags.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace mrcs::cli {

CLI::Validator finite_range(double lo, double hi) {
    const std::string allowed = "a finite number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, allowed](std::string& value) -> std::string {
            double v = 0.0;
            if (!CLI::detail::lexical_cast(value, v) || !std::isfinite(v) || v < lo || v > hi)
                return "'" + value + "' is not " + allowed;
            return {};
        },
        "FLOAT in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

CLI::Validator whole_range(int64_t lo, int64_t hi) {
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& value) -> std::string {
            int64_t v = 0;
            if (!CLI::detail::lexical_cast(value, v) || v < lo || v > hi)
                return "'" + value + "' is not a whole number in " + range;
            return {};
        },
        "INT in " + range);
}

namespace {

// An enum flag's check and conversion from its names.
template <class E>
CLI::CheckedTransformer names(const std::map<std::string, E>& map) {
    return CLI::CheckedTransformer(map);
}

}  // namespace

void add_scene_flags(CLI::App& app, RenderSettings& s, int& threads) {
    app.add_option("scene", s.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    app.add_option("--width", s.width, "image width in pixels (default: the scene's extras.image_size, else 512)")
        ->check(whole_range(1, 65536));
    app.add_option("--height", s.height, "image height in pixels (default: as --width)")->check(whole_range(1, 65536));
    app.add_option("--camera", s.camera,
                   "camera to render: 0-based in the order of the scene's camera nodes, or a name (the node's, else the "
                   "camera's); a scene without one gets a default camera framing it")
        ->capture_default_str();
    app.add_option("--spp", s.spp,
                   "samples per pixel: 1 = the pixel centre; more = stratified jittered samples, averaged "
                   "(a box-filtered pixel); for --method path, paths per pixel")
        ->check(whole_range(1, 1 << 20))->capture_default_str();
    app.add_option("--seed", s.seed, "seed of every random choice (VPLs, pixel samples, paths)")
        ->check(whole_range(0, std::numeric_limits<int64_t>::max()))->capture_default_str();
    app.add_option("--threads", threads, "worker threads (0 = all cores); the output does not depend on it")
        ->check(whole_range(0, 1024))->capture_default_str();
}

void add_vpl_flags(CLI::App& app, RenderSettings& s) {
    VplOptions& v = s.vpl;
    app.add_option("--levels", v.levels, "deepest VPL level kept: 0 = direct light only, 1 = one bounce, ...")
        ->check(whole_range(0, 16))->capture_default_str();
    app.add_option("--area-samples", v.area_samples, "level-0 VPLs per area light, stratified by area")
        ->check(whole_range(1, 1 << 24))->capture_default_str();
    app.add_option("--hemicube", v.hemicube,
                   "hemicube resolution N per level (even; 3N^2 rays per VPL), comma separated: level k+1 uses "
                   "the k-th entry, the last repeats")
        ->delimiter(',')->check(whole_range(2, 4096))->capture_default_str();
    app.add_flag("--jitter", v.jitter, "jitter each hemicube ray inside its texel");
    app.add_option("--vpl-weights", v.weights,
                   "flux of deposited VPLs: formfactor (energy-correct delta form factors) or seed (the report's formula)")
        ->transform(names<VplWeights>({{"formfactor", VplWeights::FormFactor}, {"seed", VplWeights::Seed}}))
        ->default_str("formfactor");
    app.add_option("--vpl-sampling", v.sampling,
                   "hemicube (the ray grid) or random (3N^2 stratified cosine-distributed directions)")
        ->transform(names<VplSampling>({{"hemicube", VplSampling::Hemicube}, {"random", VplSampling::Random}}))
        ->default_str("hemicube");
    app.add_option("--clamp-distance", s.clamp_distance,
                   "clamp d^2 to at least (F x scene diagonal)^2 in the VPL geometry term; 0 disables it")
        ->check(finite_range(0.0, 1.0))->capture_default_str();
    app.add_option("--sun-grid", v.sun_grid,
                   "a glTF directional light's level-1 VPLs: G x G parallel rays over the scene (cell centres, "
                   "jittered with --jitter)")
        ->check(whole_range(1, 4096))->capture_default_str();
    add_sky_flags(app, s);
}

void add_sky_flags(CLI::App& app, RenderSettings& s) {
    CLI::Option* env = app.add_option(
        "--env", s.env,
        "sky: a lat-long EXR or HDR map (+Y up, row 0 straight up, u = atan2(d.x, -d.z) / 2pi); rays that miss the "
        "scene see it, and it lights the scene as --env-lights sky suns");
    app.add_option("--env-color", s.env_color, "sky: a constant radiance R,G,B instead of a map")
        ->delimiter(',')->expected(3)->check(finite_range(0.0, 1e9))->excludes(env);
    app.add_option("--env-scale", s.env_scale, "sky: radiance scale")->check(finite_range(0.0, 1e9))->capture_default_str();
    app.add_option("--env-lights", s.vpl.env_lights,
                   "sky: suns drawn by stratified importance sampling of luminance x solid angle, each of irradiance "
                   "L / (M pdf): an unbiased estimate of the sky's direct light")
        ->check(whole_range(1, 1 << 20))->capture_default_str();
    app.add_option("--env-grid", s.vpl.env_grid,
                   "sky: each sky sun's level-1 VPLs come from G x G parallel rays, always jittered")
        ->check(whole_range(1, 4096))->capture_default_str();
}

void add_mrcs_flags(CLI::App& app, RenderSettings& s) {
    app.add_option("--rows", s.rows, "MRCS: rows r, one per near-square pixel block")
        ->check(whole_range(1, 1 << 20))->capture_default_str();
    app.add_option("--columns", s.columns,
                   "MRCS: clusters c, one scaled representative VPL each; --method random: VPLs drawn")
        ->check(whole_range(1, 1 << 26))->capture_default_str();
    app.add_option("--phase1", s.phase1, "MRCS: clusters made by phase 1 (default round(2c/3)); phase 2 splits up to c")
        ->check(whole_range(0, 1 << 26));
    app.add_option("--phase1-method", s.phase1_method,
                   "MRCS phase 1: sampling (the paper), farthest (the report) or uniform (the report's simplified one)")
        ->transform(names<Phase1Method>({{"sampling", Phase1Method::Sampling},
                                         {"farthest", Phase1Method::Farthest},
                                         {"uniform", Phase1Method::Uniform}}))
        ->default_str("sampling");
    app.add_option("--row-estimator", s.row_estimator,
                   "MRCS rows: point (one random pixel per block, the paper) or block (mean of --block-samples pixels)")
        ->transform(names<RowEstimator>({{"point", RowEstimator::Point}, {"block", RowEstimator::Block}}))
        ->default_str("point");
    app.add_option("--block-samples", s.block_samples,
                   "MRCS block estimator: stratified pixels averaged per block, or 'all' for every pixel")
        ->transform(CLI::Validator(
            [](std::string& value) -> std::string {
                if (value == "all") {
                    value = "0";
                    return {};
                }
                int k = 0;
                if (!CLI::detail::lexical_cast(value, k) || k < 1 || k > (1 << 20))
                    return "'" + value + "' is neither a whole number in [1, 1048576] nor 'all'";
                return {};
            },
            "K|all"))
        ->default_str("4");
    app.add_option("--mrcs-seed", s.mrcs_seed,
                   "MRCS and random: seed of their own choices (row pixels, centres, projections, representatives, "
                   "drawn VPLs); default --seed")
        ->check(whole_range(0, std::numeric_limits<int64_t>::max()));
}

void add_resource_flags(CLI::App& app, ResourceLimits& limits) {
    app.add_option("--max-memory", limits.max_memory,
                   "refuse a run whose estimated peak memory is larger (bytes; default: the memory available, "
                   "MemAvailable or less under a cgroup, ulimit -v or the environment's MRCS_MAX_MEMORY)")
        ->check(finite_range(1.0, 1e18));
    app.add_option("--max-vpls", limits.max_vpls,
                   "refuse a run whose VPL set could grow past this many VPLs (the bound from --area-samples, "
                   "--hemicube and --levels, before shooting)")
        ->check(whole_range(1, std::numeric_limits<int64_t>::max()))->capture_default_str();
}

void add_render_flags(CLI::App& app, RenderArgs& args) {
    RenderSettings& s = args.settings;
    RenderOutputs& o = args.outputs;
    add_scene_flags(app, s, args.threads);
    app.add_option("-o,--output", o.exr, "32-bit float EXR to write (atomically), with an `emission` layer")
        ->capture_default_str();
    app.add_option("--png", o.png, "PNG preview (default: the EXR's name with .png)");
    app.add_option("--report", o.report, "JSON report (default: the EXR's name with .json)");
    app.add_option("--overlay", o.overlay,
                   "PNG of the VPLs drawn over the preview, coloured by level (yellow 0, cyan 1, magenta 2, orange 3+), "
                   "MRCS representatives ringed in white");
    app.add_option("--method", s.method,
                   "full = every pixel against every VPL (the ground truth); mrcs = Matrix Row-Column Sampling; "
                   "random = --columns VPLs drawn in proportion to their flux, scaled to stay unbiased (the baseline "
                   "MRCS's clustering is measured against); path = unbiased diffuse path tracer")
        ->transform(names<Method>(
            {{"full", Method::Full}, {"mrcs", Method::Mrcs}, {"random", Method::Random}, {"path", Method::Path}}))
        ->default_str("full");
    add_vpl_flags(app, s);
    app.add_flag("--bias-compensation", s.bias_compensation,
                 "add back the light --clamp-distance removes, by an unbiased estimate (Kollig and Keller 2004): the "
                 "image converges to the unclamped transport of --levels (what --method path --max-bounces L converges "
                 "to) instead of darkening corners. Costs, per gather point, a gather ray and, where it finds a surface "
                 "closer than the clamp distance, shadow rays to the VPLs of the levels below the deepest, recursively "
                 "up to --levels deep; adds noise that close to surfaces. Not with --method path");
    add_mrcs_flags(app, s);
    add_resource_flags(app, s.limits);
    app.add_option("--seeds", o.seeds,
                   "MRCS: render K estimates (mrcs seeds S..S+K-1) on the same VPLs and report the relative RMSE "
                   "of each against the full render (or --reference), with mean and std")
        ->check(whole_range(1, 100000))->capture_default_str();
    app.add_option("--reference", o.reference,
                   "an EXR to measure the render against (DESIGN.md section 5 metrics in the report's `error`); "
                   "with --seeds, the full render to measure every seed against instead of rendering it");
    app.add_flag("--include-emitters", o.include_emitters,
                 "--reference: also measure the pixels that see an emitter directly (left out by default)");
    app.add_option("--rows-out", o.rows_out, "MRCS: write the reduced matrix R as .npy (blocks x VPLs x RGB, float32)");
    app.add_option("--clusters-out", o.clusters_out,
                   "MRCS: write the cluster of every VPL, the representatives and the row pixels as JSON");
    app.add_option("--max-bounces", s.max_bounces,
                   "--method path: diffuse bounces after the first hit (1 = the transport of --levels 1)")
        ->check(whole_range(0, 64))->capture_default_str();
    app.add_option("--exposure", o.exposure, "exposure of the PNG previews in stops (2^E scale)")
        ->check(finite_range(-64.0, 64.0))->capture_default_str();
    app.add_flag("--aovs", o.aovs, "add albedo, normal and depth layers to the EXR (not with --method path)");
}

void print_render_summary(const nlohmann::json& r) {
    const nlohmann::json& rays = r["shadow_rays"];
    const nlohmann::json& t = r["timings"];
    std::printf("%s: %s %dx%d, %zu VPLs, %.4g shadow rays (rows %.4g, columns %.4g), %.1f Mrays/s\n",
                r["scene"].get<std::string>().c_str(), r["method"].get<std::string>().c_str(), r["width"].get<int>(),
                r["height"].get<int>(), r["vpls"].get<size_t>(), rays["total"].get<double>(), rays["rows"].get<double>(),
                rays["columns"].get<double>(), r["mrays_per_s"].get<double>());
    std::printf("seconds: load %.2f, bvh %.2f, vpls %.2f, gather %.2f, rows %.2f, clustering %.2f, columns %.2f, "
                "total %.2f\n",
                t["load"].get<double>(), t["bvh"].get<double>(), t["vpls"].get<double>(), t["gather"].get<double>(),
                t["rows"].get<double>(),
                t["clustering"].get<double>(), t["columns"].get<double>(), t["total"].get<double>());
    if (r.value("ranks", 1) > 1)
        std::printf("ranks: %d, %.2f s communicating, %.3g MB sent\n", r["ranks"].get<int>(),
                    r["communication"]["seconds"].get<double>(), r["communication"]["bytes_sent"].get<double>() * 1e-6);
    if (r.contains("error"))
        std::printf("against %s: relative RMSE %.4f%% over %zu pixels (%zu seeing an emitter left out)\n",
                    r["error"]["reference"].get<std::string>().c_str(), 100.0 * r["error"]["relative_rmse"].get<double>(),
                    r["error"]["pixels_compared"].get<size_t>(), r["error"]["pixels_excluded"].get<size_t>());
    const nlohmann::json& o = r["outputs"];
    std::printf("wrote %s, %s, %s\n", o["exr"].get<std::string>().c_str(), o["png"].get<std::string>().c_str(),
                o["report"].get<std::string>().c_str());
}

}  // namespace mrcs::cli
