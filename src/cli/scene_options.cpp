#include "scene_options.h"

#include "mrcs/gltf_loader.h"

#include <iostream>

namespace mrcs::cli {

void add_scene_flags(CLI::App& app, SceneArgs& a) {
    app.add_option("scene", a.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    app.add_option("--width", a.width, "image width in pixels (default: the scene's extras.image_size, else 512)")
        ->check(CLI::Range(1, 65536));
    app.add_option("--height", a.height, "image height in pixels (default: as --width)")->check(CLI::Range(1, 65536));
    app.add_option("--camera", a.camera,
                   "camera to render: 0-based in the order of the scene's camera nodes, or a name (the node's, else the "
                   "camera's); a scene without one gets a default camera framing it")
        ->capture_default_str();
    app.add_option("--spp", a.spp,
                   "samples per pixel: 1 = the pixel centre; more = stratified jittered samples, averaged "
                   "(a box-filtered pixel); for --method path, paths per pixel")
        ->check(CLI::Range(1, 1 << 20))->capture_default_str();
    app.add_option("--seed", a.seed, "seed of every random choice (VPLs, pixel samples, paths)")->capture_default_str();
    app.add_option("--threads", a.threads, "worker threads (0 = all cores); the output does not depend on it")
        ->check(CLI::NonNegativeNumber)->capture_default_str();
}

void add_vpl_flags(CLI::App& app, VplArgs& a) {
    app.add_option("--levels", a.vpl.levels, "deepest VPL level kept: 0 = direct light only, 1 = one bounce, ...")
        ->check(CLI::Range(0, 16))->capture_default_str();
    app.add_option("--area-samples", a.vpl.area_samples, "level-0 VPLs per area light, stratified by area")
        ->check(CLI::Range(1, 1 << 24))->capture_default_str();
    app.add_option("--hemicube", a.vpl.hemicube,
                   "hemicube resolution N per level (even; 3N^2 rays per VPL), comma separated: level k+1 uses "
                   "the k-th entry, the last repeats")
        ->delimiter(',')->check(CLI::Range(2, 4096))->capture_default_str();
    app.add_flag("--jitter", a.vpl.jitter, "jitter each hemicube ray inside its texel");
    app.add_option("--vpl-weights", a.weights,
                   "flux of deposited VPLs: formfactor (energy-correct delta form factors) or seed (the report's formula)")
        ->check(CLI::IsMember({"formfactor", "seed"}))->capture_default_str();
    app.add_option("--vpl-sampling", a.sampling,
                   "hemicube (the ray grid) or random (3N^2 stratified cosine-distributed directions)")
        ->check(CLI::IsMember({"hemicube", "random"}))->capture_default_str();
    app.add_option("--clamp-distance", a.clamp_distance,
                   "clamp d^2 to at least (F x scene diagonal)^2 in the VPL geometry term; 0 disables it")
        ->check(CLI::Range(0.0, 1.0))->capture_default_str();
}

void add_mrcs_flags(CLI::App& app, MrcsArgs& a) {
    app.add_option("--rows", a.rows, "MRCS: rows r, one per near-square pixel block")
        ->check(CLI::Range(1, 1 << 20))->capture_default_str();
    app.add_option("--columns", a.columns, "MRCS: clusters c, one scaled representative VPL each")
        ->check(CLI::Range(1, 1 << 26))->capture_default_str();
    app.add_option("--phase1", a.phase1, "MRCS: clusters made by phase 1 (default round(2c/3)); phase 2 splits up to c")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--phase1-method", a.phase1_method,
                   "MRCS phase 1: sampling (the paper), farthest (the report) or uniform (the report's simplified one)")
        ->check(CLI::IsMember({"sampling", "farthest", "uniform"}))->capture_default_str();
    app.add_option("--row-estimator", a.estimator,
                   "MRCS rows: point (one random pixel per block, the paper) or block (mean of --block-samples pixels)")
        ->check(CLI::IsMember({"point", "block"}))->capture_default_str();
    app.add_option("--block-samples", a.block_samples,
                   "MRCS block estimator: stratified pixels averaged per block, or 'all' for every pixel")
        ->capture_default_str();
    app.add_option("--mrcs-seed", a.mrcs_seed,
                   "MRCS: seed of its own choices (row pixels, centres, projections, representatives); default --seed")
        ->check(CLI::NonNegativeNumber);
}

MrcsOptions resolve_mrcs_options(const MrcsArgs& a, uint64_t seed) {
    MrcsOptions o;
    o.rows.rows = a.rows;
    o.rows.estimator = a.estimator == "block" ? RowEstimator::Block : RowEstimator::Point;
    if (a.block_samples == "all") {
        o.rows.block_samples = 0;
    } else {
        try {
            size_t used = 0;
            o.rows.block_samples = std::stoi(a.block_samples, &used);
            if (used != a.block_samples.size() || o.rows.block_samples < 1) throw std::invalid_argument("");
        } catch (const std::exception&) {
            throw Error("--block-samples must be a whole number of at least 1 or 'all', got '" + a.block_samples + "'");
        }
    }
    o.clustering.columns = a.columns;
    o.clustering.phase1 = a.phase1;
    o.clustering.phase1_method = a.phase1_method == "farthest" ? Phase1Method::Farthest
                                 : a.phase1_method == "uniform" ? Phase1Method::Uniform
                                                                : Phase1Method::Sampling;
    o.seed = a.mrcs_seed >= 0 ? static_cast<uint64_t>(a.mrcs_seed) : seed;
    return o;
}

nlohmann::json parameters_json(const MrcsArgs& a, const MrcsOptions& o) {
    return {{"rows", a.rows},
            {"columns", a.columns},
            {"phase1", o.clustering.phase1_clusters()},
            {"phase1_method", a.phase1_method},
            {"row_estimator", a.estimator},
            {"block_samples", a.block_samples},
            {"mrcs_seed", o.seed}};
}

LoadedScene load_scene(const SceneArgs& args, Timings& timings) {
    LoadedScene s;
    Stopwatch load;
    std::vector<std::string> warnings;
    s.scene = load_gltf(args.scene, &warnings);
    for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
    timings.load = load.seconds();

    const Camera& camera = select_camera(s.scene, args.camera, args.scene);
    glm::ivec2 size = s.scene.image_size.value_or(glm::ivec2(512, 512));
    if (args.width > 0) size = glm::ivec2(args.width, args.height > 0 ? args.height : args.width);
    else if (args.height > 0) size = glm::ivec2(args.height, args.height);

    Stopwatch bvh;
    s.tracer = std::make_unique<RayTracer>(s.scene);
    timings.bvh = bvh.seconds();
    s.camera = std::make_unique<ImageCamera>(camera, size.x, size.y);
    s.diagonal = s.scene.bounds().diagonal();
    return s;
}

VplOptions resolve_vpl_options(const VplArgs& args, uint64_t seed) {
    VplOptions o = args.vpl;
    o.weights = args.weights == "seed" ? VplWeights::Seed : VplWeights::FormFactor;
    o.sampling = args.sampling == "random" ? VplSampling::Random : VplSampling::Hemicube;
    o.seed = seed;
    for (int n : o.hemicube)
        if (n % 2 != 0) throw Error("--hemicube: resolution " + std::to_string(n) + " is odd; it must be even");
    return o;
}

ShadingOptions shading_options(const VplArgs& args, const LoadedScene& scene) {
    ShadingOptions o;
    o.clamp_distance = args.clamp_distance * scene.diagonal;
    return o;
}

nlohmann::json parameters_json(const SceneArgs& s, const VplArgs& v) {
    return {{"camera", s.camera},        {"spp", s.spp},
            {"levels", v.vpl.levels},    {"area_samples", v.vpl.area_samples},
            {"hemicube", v.vpl.hemicube}, {"jitter", v.vpl.jitter},
            {"vpl_weights", v.weights},  {"vpl_sampling", v.sampling},
            {"clamp_distance", v.clamp_distance}};
}

}  // namespace mrcs::cli
