#include "mrcs/render_flags.h"

#include "mrcs/camera.h"
#include "mrcs/method.h"

#include <algorithm>
#include <limits>
#include <map>

namespace mrcs {

CLI::Validator validator(const FlagCheck& check) { return CLI::Validator(check.check, check.description); }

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
        ->check(validator(whole_range(1, 65536)));
    app.add_option("--height", s.height, "image height in pixels (default: as --width)")->check(validator(whole_range(1, 65536)));
    app.add_option("--camera", s.camera,
                   "camera to render: 0-based in the order of the scene's camera nodes, a name (the node's, else the "
                   "camera's), or a look-at 'eye=X,Y,Z;target=X,Y,Z;up=X,Y,Z;fov=DEG' (up default 0,1,0, fov vertical "
                   "in degrees, default 45); a scene without one gets a default camera framing it")
        ->check(validator(camera_check()))->capture_default_str();
    app.add_option("--spp", s.spp,
                   "samples per pixel: 1 = the pixel centre; more = stratified jittered samples, averaged "
                   "(a box-filtered pixel); for --method path, paths per pixel")
        ->check(validator(whole_range(1, 1 << 20)))->capture_default_str();
    app.add_option("--edge-spp", s.edge_spp,
                   "samples of each pixel that straddles an edge (a neighbour's centre hit is on another mesh or "
                   "material, differs in emission, or its normal is over 25 degrees away or its depth over 2% off "
                   "the pixel's own surface plane): "
                   "M stratified samples there, --spp elsewhere, each pixel the mean of its own; at least --spp; "
                   "for --method path, paths at edge pixels; 0 = off")
        ->check(validator(whole_range(0, 1 << 20)))->capture_default_str();
    app.add_option("--seed", s.seed, "seed of every random choice (VPLs, pixel samples, paths)")
        ->check(validator(whole_range(0, std::numeric_limits<int64_t>::max())))->capture_default_str();
    app.add_option("--threads", threads, "worker threads (0 = all cores); the output does not depend on it")
        ->check(validator(whole_range(0, 1024)))->capture_default_str();
}

void add_vpl_flags(CLI::App& app, RenderSettings& s) {
    VplOptions& v = s.vpl;
    app.add_option("--levels", v.levels, "deepest VPL level kept: 0 = direct light only, 1 = one bounce, ...")
        ->check(validator(whole_range(0, 16)))->capture_default_str();
    app.add_option("--area-samples", v.area_samples, "level-0 VPLs per area light, stratified by area")
        ->check(validator(whole_range(1, 1 << 24)))->capture_default_str();
    app.add_option("--hemicube", v.hemicube,
                   "hemicube resolution N per level (even; 3N^2 rays per VPL), comma separated: level k+1 uses "
                   "the k-th entry, the last repeats")
        ->delimiter(',')->check(validator(whole_range(2, 4096)))->capture_default_str();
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
        ->check(validator(finite_range(0.0, 1.0)))->capture_default_str();
    app.add_option("--sun-grid", v.sun_grid,
                   "a glTF directional light's level-1 VPLs: G x G parallel rays over the scene (cell centres, "
                   "jittered with --jitter)")
        ->check(validator(whole_range(1, 4096)))->capture_default_str();
    add_sky_flags(app, s);
}

void add_sky_flags(CLI::App& app, RenderSettings& s) {
    CLI::Option* env = app.add_option(
        "--env", s.env,
        "sky: a lat-long EXR or HDR map (+Y up, row 0 straight up, u = atan2(d.x, -d.z) / 2pi); rays that miss the "
        "scene see it, and it lights the scene as --env-lights sky suns");
    app.add_option("--env-color", s.env_color, "sky: a constant radiance R,G,B instead of a map")
        ->delimiter(',')->expected(3)->check(validator(finite_range(0.0, 1e9)))->excludes(env);
    app.add_option("--env-scale", s.env_scale, "sky: radiance scale")->check(validator(finite_range(0.0, 1e9)))->capture_default_str();
    app.add_option("--env-lights", s.vpl.env_lights,
                   "sky: suns drawn by stratified importance sampling of luminance x solid angle, each of irradiance "
                   "L / (M pdf): an unbiased estimate of the sky's direct light")
        ->check(validator(whole_range(1, 1 << 20)))->capture_default_str();
    app.add_option("--env-grid", s.vpl.env_grid,
                   "sky: each sky sun's level-1 VPLs come from G x G parallel rays, always jittered")
        ->check(validator(whole_range(1, 4096)))->capture_default_str();
}

void add_method_flags(CLI::App& app, RenderSettings& s, const std::vector<std::string>& names) {
    std::vector<std::string> added;
    for (const std::string& name : names)
        for (const MethodFlag& flag : find_method(name).flags) {
            if (std::find(added.begin(), added.end(), flag.name) != added.end()) continue;
            added.push_back(flag.name);
            // The group: every method that takes the flag.
            std::string group;
            for (const MethodEntry* m : methods())
                for (const MethodFlag& f : m->flags)
                    if (f.name == flag.name) group += (group.empty() ? "--method " : ", ") + m->name;
            CLI::Option* option = app.add_option_function<std::string>(
                "--" + flag.name, [&s, name = flag.name](const std::string& value) { s.method_flags.set(name, value); },
                flag.help);
            option->check(CLI::Validator(flag.check.check, ""))->type_name(flag.check.description)->group(group);
            if (!flag.default_text.empty()) option->default_str(flag.default_text);
        }
}

void add_resource_flags(CLI::App& app, ResourceLimits& limits) {
    app.add_option("--max-memory", limits.max_memory,
                   "refuse a run whose estimated peak memory is larger (bytes; default: the memory available, "
                   "MemAvailable or less under a cgroup, ulimit -v or the environment's MRCS_MAX_MEMORY)")
        ->check(validator(finite_range(1.0, 1e18)));
    app.add_option("--max-vpls", limits.max_vpls,
                   "refuse a run whose VPL set could grow past this many VPLs (the bound from --area-samples, "
                   "--hemicube and --levels, before shooting)")
        ->check(validator(whole_range(1, std::numeric_limits<int64_t>::max())))->capture_default_str();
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
    std::vector<std::string> every_method;
    std::string summaries;
    for (const MethodEntry* m : methods()) {
        every_method.push_back(m->name);
        summaries += (summaries.empty() ? "" : "; ") + m->name + " = " + m->summary;
    }
    app.add_option("--method", s.method, summaries + " (`mrcs methods` lists them with their flags)")
        ->check(validator(one_of(every_method)))->capture_default_str();
    add_vpl_flags(app, s);
    app.add_flag("--bias-compensation", s.bias_compensation,
                 "add back the light --clamp-distance removes, by an unbiased estimate (Kollig and Keller 2004): the "
                 "image converges to the unclamped transport of --levels (what --method path --max-bounces L converges "
                 "to) instead of darkening corners. Costs, per gather point, a gather ray and, where it finds a surface "
                 "closer than the clamp distance, shadow rays to the VPLs of the levels below the deepest, recursively "
                 "up to --levels deep; adds noise that close to surfaces. Not with --method path");
    add_resource_flags(app, s.limits);
    app.add_option("--reference", o.reference,
                   "an EXR to measure the render against (docs/DESIGN.md section 5 metrics in the report's `error`; "
                   "a sparse reference, with a `sampled` layer, on its sampled pixels with standard errors); "
                   "with --seeds, the full render to measure every seed against instead of rendering it");
    app.add_flag("--include-emitters", o.include_emitters,
                 "--reference: also measure the pixels that see an emitter directly (left out by default)");
    app.add_flag("--allow-nonfinite", o.allow_nonfinite, "--reference: count NaN and infinite pixels and leave them out (an error by default)");
    app.add_option("--rows-out", o.rows_out, "MRCS: write the reduced matrix R as .npy (blocks x VPLs x RGB, float32)");
    app.add_option("--clusters-out", o.clusters_out,
                   "MRCS: write the cluster of every VPL, the representatives and the row pixels as JSON");
    app.add_option("--exposure", o.exposure, "exposure of the PNG previews in stops (2^E scale)")
        ->check(validator(finite_range(-64.0, 64.0)))->capture_default_str();
    app.add_flag("--aovs", o.aovs, "add albedo, normal and depth layers to the EXR, and with --edge-spp an edge layer (1 at the pixels "
                  "that took --edge-spp samples); not with --method path");
    add_method_flags(app, s, every_method);
}

}  // namespace mrcs
