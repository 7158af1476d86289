#include "mrcs/settings.h"

#include "mrcs/camera.h"
#include "mrcs/common.h"
#include "mrcs/method.h"
#include "mrcs/tev.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <type_traits>

namespace mrcs {

namespace {

std::string number_text(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);  // as finite_range writes it
    return text;
}

// A field's value as the text its flag takes, and back (the text already through the check).
template <class T>
std::string to_text(const T& v, const FlagCheck& check) {
    if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else if constexpr (std::is_enum_v<T>) return check.choices.at(static_cast<size_t>(v));
    else if constexpr (std::is_floating_point_v<T>) return number_text(v);
    else if constexpr (std::is_integral_v<T>) return std::to_string(v);
    else if constexpr (std::is_same_v<T, std::string>) return v;
    else {  // a list
        std::string text;
        for (const auto& item : v) text += (text.empty() ? "" : ",") + to_text(item, check);
        return text;
    }
}

template <class T>
void from_text(const std::string& text, const FlagCheck& check, T& v) {
    if constexpr (std::is_same_v<T, bool>) v = text == "true";
    else if constexpr (std::is_enum_v<T>)
        v = static_cast<T>(std::find(check.choices.begin(), check.choices.end(), text) - check.choices.begin());
    else if constexpr (std::is_floating_point_v<T>) v = static_cast<T>(std::stod(text));
    else if constexpr (std::is_unsigned_v<T>) v = static_cast<T>(std::stoull(text));
    else if constexpr (std::is_integral_v<T>) v = static_cast<T>(std::stoll(text));
    else if constexpr (std::is_same_v<T, std::string>) v = text;
    else {
        v.clear();
        for (const std::string& part : CLI::detail::split(text, ',')) {
            v.emplace_back();
            from_text(part, check, v.back());
        }
    }
}

// A flag's text as JSON of its kind: a number, true/false, a list, a string; null for no text.
nlohmann::json json_of(const FlagCheck& check, const std::string& text) {
    if (text.empty()) return nullptr;
    switch (check.kind) {
    case FlagKind::Int: return std::stoll(text);
    case FlagKind::Float: return std::stod(text);
    case FlagKind::Bool: return text == "true";
    case FlagKind::IntList:
    case FlagKind::Rgb: {
        nlohmann::json list = nlohmann::json::array();
        for (const std::string& part : CLI::detail::split(text, ','))
            list.push_back(check.kind == FlagKind::Rgb ? nlohmann::json(std::stod(part)) : nlohmann::json(std::stoll(part)));
        return list;
    }
    default: return text;
    }
}

// Where a setting lives in RenderArgs.
enum Reader : bool { kEveryMethod = false, kVplMethods = true };

struct Membership {
    SettingGroup group;
    Reader readers;
    unsigned keys;
    bool parameter = true;
    bool needs_sky = false;
    std::string default_help = {};
};

// A setting of the field `field(args)` (a lambda returning a reference into RenderArgs).
template <class Field>
Setting setting(std::string name, std::string help, FlagCheck check, Membership m, Field field) {
    auto get = [field, check](const RenderArgs& a) { return to_text(field(a), check); };
    auto set = [field, check](RenderArgs& a, const std::string& text) { from_text(text, check, field(a)); };
    return {std::move(name), std::move(help), std::move(check), m.group, m.readers == kVplMethods, m.keys,
            m.parameter, m.needs_sky, std::move(m.default_help), get, set};
}

constexpr int64_t kMaxSeed = std::numeric_limits<int64_t>::max();
// --spp's and --edge-spp's largest: a sparse reference's half needs 6M paths a pixel for 0.1% noise
// in the office, and --edge-spp must be able to reach any --spp (it is at least --spp).
constexpr int kMaxSamplesPerPixel = 1 << 24;
constexpr unsigned kSky = kSkyKey | kVplKey | kGatherKey;  // the sky lights the VPLs and is seen by the gather points

}  // namespace

const std::vector<Setting>& settings() {
    using G = SettingGroup;
    static const std::vector<Setting> list = {
        setting("scene", "glTF 2.0 scene (.gltf or .glb)", any_text("SCENE.gltf", FlagKind::File),
                {G::Scene, kEveryMethod, kSceneKey | kVplKey | kGatherKey, false},
                [](auto& a) -> auto& { return a.settings.scene; }),
        setting("width", "image width in pixels", whole_range(1, 65536),
                {G::Scene, kEveryMethod, kGatherKey, false, false, "the scene's extras.image_size, else 512"},
                [](auto& a) -> auto& { return a.settings.width; }),
        setting("height", "image height in pixels", whole_range(1, 65536),
                {G::Scene, kEveryMethod, kGatherKey, false, false, "as --width"},
                [](auto& a) -> auto& { return a.settings.height; }),
        setting("camera",
                "camera to render: 0-based in the order of the scene's camera nodes, a name (the node's, else the "
                "camera's), or a look-at 'eye=X,Y,Z;target=X,Y,Z;up=X,Y,Z;fov=DEG' (up default 0,1,0, fov vertical "
                "in degrees, default 45); a scene without one gets a default camera framing it",
                camera_check(), {G::Scene, kEveryMethod, kGatherKey},
                [](auto& a) -> auto& { return a.settings.camera; }),
        setting("spp",
                "samples per pixel: 1 = the pixel centre; more = stratified jittered samples, averaged "
                "(a box-filtered pixel); for --method path, paths per pixel",
                whole_range(1, kMaxSamplesPerPixel), {G::Scene, kEveryMethod, kGatherKey},
                [](auto& a) -> auto& { return a.settings.spp; }),
        setting("edge-spp",
                "samples of each pixel that straddles an edge (a neighbour's centre hit is on another mesh or "
                "material, differs in emission, or its normal is over 25 degrees away or its depth over 2% off "
                "the pixel's own surface plane): M stratified samples there, --spp elsewhere, each pixel the mean "
                "of its own; at least --spp; for --method path, paths at edge pixels; 0 = off",
                whole_range(0, kMaxSamplesPerPixel), {G::Scene, kEveryMethod, kGatherKey},
                [](auto& a) -> auto& { return a.settings.edge_spp; }),
        setting("seed", "seed of every random choice (VPLs, pixel samples, paths)", whole_range(0, kMaxSeed),
                {G::Scene, kEveryMethod, kVplKey | kGatherKey}, [](auto& a) -> auto& { return a.settings.seed; }),
        setting("materials",
                "how surfaces reflect: gltf (the glTF 2.0 metallic-roughness BRDF, normal, metallic-roughness and "
                "emissive maps, samplers' filters) or lambert (albedo = base colour and nothing else: what mrcs "
                "rendered before glTF materials)",
                one_of({"gltf", "lambert"}), {G::Scene, kEveryMethod, kSceneKey | kVplKey | kGatherKey},  // MaterialModel's order
                [](auto& a) -> auto& { return a.settings.materials; }),
        setting("threads", "worker threads (0 = all cores); the output does not depend on it", whole_range(0, 1024),
                {G::Run, kEveryMethod, 0, false}, [](auto& a) -> auto& { return a.threads; }),
        setting("levels", "deepest VPL level kept: 0 = direct light only, 1 = one bounce, ...", whole_range(0, 16),
                {G::Vpls, kVplMethods, kVplKey}, [](auto& a) -> auto& { return a.settings.vpl.levels; }),
        setting("area-samples", "level-0 VPLs per area light, stratified by area", whole_range(1, 1 << 24),
                {G::Vpls, kVplMethods, kVplKey}, [](auto& a) -> auto& { return a.settings.vpl.area_samples; }),
        setting("hemicube",
                "hemicube resolution N per level (even; 3N^2 rays per VPL), comma separated: level k+1 uses the "
                "k-th entry, the last repeats",
                whole_list(2, 4096), {G::Vpls, kVplMethods, kVplKey},
                [](auto& a) -> auto& { return a.settings.vpl.hemicube; }),
        setting("jitter",
                "jitter each hemicube ray inside its texel, a glTF sun's grid rays inside their cells and a "
                "pixel's single gather point (--spp 1) inside the pixel, all keyed by --seed: what --passes needs to "
                "converge at edges and on the VPLs' own texel pattern",
                switch_flag(), {G::Vpls, kVplMethods, kVplKey | kGatherKey},
                [](auto& a) -> auto& { return a.settings.vpl.jitter; }),
        setting("vpl-weights",
                "flux of deposited VPLs: formfactor (energy-correct delta form factors) or seed (the report's formula)",
                one_of({"formfactor", "seed"}), {G::Vpls, kVplMethods, kVplKey},  // VplWeights' order
                [](auto& a) -> auto& { return a.settings.vpl.weights; }),
        setting("vpl-sampling", "hemicube (the ray grid) or random (3N^2 stratified cosine-distributed directions)",
                one_of({"hemicube", "random"}), {G::Vpls, kVplMethods, kVplKey},  // VplSampling's order
                [](auto& a) -> auto& { return a.settings.vpl.sampling; }),
        setting("vpl-emission",
                "how a VPL on a non-Lambertian surface emits: brdf (its surface's BRDF for the direction its light "
                "came from, so the full render converges to --method path) or diffuse (a cosine VPL of the "
                "surface's directional albedo for that direction, Hasan 2007); the same on Lambertian surfaces",
                one_of({"brdf", "diffuse"}), {G::Vpls, kVplMethods, kVplKey},  // VplEmission's order
                [](auto& a) -> auto& { return a.settings.vpl.emission; }),
        setting("clamp-distance",
                "clamp d^2 to at least (F x scene diagonal)^2 in the VPL geometry term; 0 disables it",
                finite_range(0.0, 1.0), {G::Vpls, kVplMethods, 0},  // applied when shading, not to the VPL set
                [](auto& a) -> auto& { return a.settings.clamp_distance; }),
        setting("sun-grid",
                "a glTF directional light's level-1 VPLs: G x G parallel rays over the scene (cell centres, "
                "jittered with --jitter)",
                whole_range(1, 4096), {G::Vpls, kVplMethods, kVplKey},
                [](auto& a) -> auto& { return a.settings.vpl.sun_grid; }),
        setting("env",
                "sky: a lat-long EXR or HDR map (+Y up, row 0 straight up, u = atan2(d.x, -d.z) / 2pi); rays that "
                "miss the scene see it, and it lights the scene as --env-lights sky suns; not with --env-color",
                any_text("FILE.exr|FILE.hdr", FlagKind::File), {G::Sky, kEveryMethod, kSky, true, false, "none"},
                [](auto& a) -> auto& { return a.settings.env; }),
        setting("env-color", "sky: a constant radiance R,G,B instead of a map", rgb_range(0.0, 1e9),
                {G::Sky, kEveryMethod, kSky, true, false, "none"},
                [](auto& a) -> auto& { return a.settings.env_color; }),
        setting("env-scale", "sky: radiance scale", finite_range(0.0, 1e9), {G::Sky, kEveryMethod, kSky, true, true},
                [](auto& a) -> auto& { return a.settings.env_scale; }),
        setting("env-lights",
                "sky: suns drawn by stratified importance sampling of luminance x solid angle, each of irradiance "
                "L / (M pdf): an unbiased estimate of the sky's direct light",
                whole_range(1, 1 << 20), {G::Sky, kVplMethods, kVplKey, true, true},
                [](auto& a) -> auto& { return a.settings.vpl.env_lights; }),
        setting("env-grid", "sky: each sky sun's level-1 VPLs come from G x G parallel rays, always jittered",
                whole_range(1, 4096), {G::Sky, kVplMethods, kVplKey, true, true},
                [](auto& a) -> auto& { return a.settings.vpl.env_grid; }),
        setting("bias-compensation",
                "add back the light --clamp-distance removes, by an unbiased estimate (Kollig and Keller 2004): the "
                "image converges to the unclamped transport of --levels (what --method path --max-bounces L "
                "converges to) instead of darkening corners. Costs, per gather point, a gather ray and, where it "
                "finds a surface closer than the clamp distance, shadow rays to the VPLs of the levels below the "
                "deepest, recursively up to --levels deep; adds noise that close to surfaces",
                switch_flag(), {G::Shading, kVplMethods, 0},  // applied after shading
                [](auto& a) -> auto& { return a.settings.bias_compensation; }),
        setting("passes",
                "progressive passes: K independent VPL sets rendered one after the other and averaged, pass p the "
                "render with --seed S+p (and --mrcs-seed, --lightcuts-seed M+p where given); memory one pass's; "
                "with --time-budget the most passes",
                whole_range(1, 1 << 20), {G::Shading, kVplMethods, 0, true, false, "1; unlimited with --time-budget"},
                [](auto& a) -> auto& { return a.settings.passes; }),
        setting("time-budget",
                "progressive passes until this many seconds are spent (at least one; a pass started before the end "
                "is finished); 0 = none",
                finite_range(0.0, 1e9), {G::Shading, kVplMethods, 0},
                [](auto& a) -> auto& { return a.settings.time_budget; }),
        setting("clamp-decay",
                "with --passes: pass p clamps at --clamp-distance x (p+1)^-B, so that the mean converges to the "
                "unclamped image (B < 1/2 keeps its variance falling; 1/4 balances the clamp's bias against its "
                "noise); 0 = the same clamp every pass",
                finite_range(0.0, 1.0), {G::Shading, kVplMethods, 0},
                [](auto& a) -> auto& { return a.settings.clamp_decay; }),
        setting("resume",
                "continue the progressive render of this EXR (its passes, seeds and running sums are in it) up to "
                "--passes or --time-budget; refused where a setting differs",
                any_text("FILE.exr", FlagKind::File), {G::Outputs, kVplMethods, 0, false, false, "none"},
                [](auto& a) -> auto& { return a.settings.resume; }),
        setting("max-memory",
                "refuse a run whose estimated peak memory is larger (bytes)", finite_range(1.0, 1e18),
                {G::Run, kEveryMethod, 0, false, false,
                 "the memory available: MemAvailable, or less under a cgroup, ulimit -v or the environment's "
                 "MRCS_MAX_MEMORY"},
                [](auto& a) -> auto& { return a.settings.limits.max_memory; }),
        setting("max-vpls",
                "refuse a run whose VPL set could grow past this many VPLs (the bound from --area-samples, "
                "--hemicube and --levels, before shooting)",
                whole_range(1, kMaxSeed), {G::Run, kEveryMethod, 0, false},
                [](auto& a) -> auto& { return a.settings.limits.max_vpls; }),
        setting("max-matrix-bytes", "refuse to write a larger A (bytes)", finite_range(1.0, 1e18),
                {G::Matrix, kEveryMethod, 0, false},
                [](auto& a) -> auto& { return a.settings.limits.max_matrix_bytes; }),
        setting("output", "32-bit float EXR to write (atomically), with an `emission` layer",
                any_text("FILE.exr"), {G::Outputs, kEveryMethod, 0, false},
                [](auto& a) -> auto& { return a.outputs.exr; }),
        setting("png", "PNG preview", any_text("FILE.png"), {G::Outputs, kEveryMethod, 0, false, false,
                                                               "the EXR's name with .png"},
                [](auto& a) -> auto& { return a.outputs.png; }),
        setting("report", "JSON report", any_text("FILE.json"),
                {G::Outputs, kEveryMethod, 0, false, false, "the EXR's name with .json"},
                [](auto& a) -> auto& { return a.outputs.report; }),
        setting("overlay",
                "PNG of the VPLs drawn over the preview, coloured by level (yellow 0, cyan 1, magenta 2, orange 3+), "
                "what the method marks (MRCS's representatives) ringed in white",
                any_text("FILE.png"), {G::Outputs, kVplMethods, 0, false, false, "none"},
                [](auto& a) -> auto& { return a.outputs.overlay; }),
        setting("reference",
                "an EXR to measure the render against (docs/DESIGN.md section 5 metrics in the report's `error`; a "
                "sparse reference, with a `sampled` layer, on its sampled pixels with standard errors); with "
                "--seeds, the full render to measure every seed against instead of rendering it",
                any_text("FILE.exr", FlagKind::File), {G::Outputs, kEveryMethod, 0, false, false, "none"},
                [](auto& a) -> auto& { return a.outputs.reference; }),
        setting("include-emitters",
                "--reference: also measure the pixels that see an emitter directly (left out by default)",
                switch_flag(), {G::Outputs, kEveryMethod, 0, false},
                [](auto& a) -> auto& { return a.outputs.include_emitters; }),
        setting("allow-nonfinite", "--reference: count NaN and infinite pixels and leave them out (an error by default)",
                switch_flag(), {G::Outputs, kEveryMethod, 0, false},
                [](auto& a) -> auto& { return a.outputs.allow_nonfinite; }),
        setting("exposure", "exposure of the PNG previews in stops (2^E scale)", finite_range(-64.0, 64.0),
                {G::Outputs, kEveryMethod, 0, false}, [](auto& a) -> auto& { return a.outputs.exposure; }),
        setting("tev",
                "show the render in a running tev (the HDR viewer) as it goes, over its IPC protocol: the image "
                "created with the EXR's layers, updated block by block as they finish and whole at the end; PORT "
                "alone is on 127.0.0.1 (tev listens on 14158); a tev that is not there, or goes, is a warning, "
                "never a failed render",
                tev_address_check(), {G::Outputs, kEveryMethod, 0, false, false, "none"},
                [](auto& a) -> auto& { return a.outputs.tev; }),
        setting("aovs",
                "add albedo, normal and depth layers to the EXR (the gather points'), and with --edge-spp an edge "
                "layer (1 at the pixels that took --edge-spp samples)",
                switch_flag(), {G::Outputs, kVplMethods, 0, false}, [](auto& a) -> auto& { return a.outputs.aovs; }),
    };
    return list;
}

std::string Setting::default_text() const { return default_help.empty() ? get(RenderArgs{}) : std::string(); }

nlohmann::json Setting::value(const RenderArgs& args) const { return json_of(check, get(args)); }

bool Setting::read_by(const MethodEntry& method) const {
    return !vpl_methods_only || method.input == MethodInput::Vpls;
}

const Setting* find_setting(const std::string& name) {
    for (const Setting& s : settings())
        if (s.name == name) return &s;
    return nullptr;
}

void set_setting(RenderArgs& args, const Setting& setting, std::string text) {
    const std::string wrong = setting.check.check(text);
    if (!wrong.empty()) throw Error("--" + setting.name + ": " + wrong);
    setting.set(args, text);
    args.settings.given.insert(setting.name);
}

std::string cache_key(const RenderSettings& s, CacheKey key) {
    RenderArgs args;
    args.settings = s;
    nlohmann::json members = nlohmann::json::object();
    for (const Setting& setting : settings()) {
        if (!(setting.keys & key) || (setting.needs_sky && !s.has_sky())) continue;
        nlohmann::json v = setting.value(args);
        if (setting.check.kind == FlagKind::File && v.is_string())
            v = std::filesystem::absolute(v.get<std::string>()).lexically_normal().string();
        members[setting.name] = v;
    }
    return members.dump();
}

namespace {

bool lists(const MethodEntry& method, const std::string& name) {
    return std::any_of(method.flags.begin(), method.flags.end(), [&](const MethodFlag& f) { return f.name == name; });
}

std::vector<std::string> readers(const std::string& name) {
    std::vector<std::string> names;
    for (const MethodEntry* m : methods())
        if (method_reads(*m, name)) names.push_back(m->name);
    return names;
}

const char* kind_name(FlagKind kind) {
    switch (kind) {
    case FlagKind::Int: return "int";
    case FlagKind::Float: return "float";
    case FlagKind::Bool: return "bool";
    case FlagKind::File: return "file";
    case FlagKind::Enum: return "enum";
    case FlagKind::IntList: return "int_list";
    case FlagKind::Rgb: return "rgb";
    case FlagKind::Text: break;
    }
    return "text";
}

nlohmann::json flag_json(const std::string& name, const std::string& help, const FlagCheck& check,
                         const nlohmann::json& default_value, const std::vector<std::string>& commands) {
    return {{"name", name}, {"kind", kind_name(check.kind)}, {"default", default_value}, {"help", help},
            {"allowed", check.description}, {"choices", check.choices}, {"methods", readers(name)},
            {"commands", commands}};
}

}  // namespace

bool method_reads(const MethodEntry& method, const std::string& name) {
    if (const Setting* s = find_setting(name)) return s->read_by(method);
    if (lists(method, name)) return true;
    for (const MethodEntry* m : methods())
        if (lists(*m, name)) return false;
    return true;  // not a flag: another check names it
}

std::string not_read_message(const MethodEntry& method, const std::string& name) {
    return "--" + name + " is not read by --method " + method.name + " (it is read by " + either(readers(name)) + ")";
}

nlohmann::json settings_json() {
    nlohmann::json list = nlohmann::json::array();
    for (const Setting& s : settings()) {
        std::vector<std::string> commands;
        if (s.group != SettingGroup::Matrix) commands.push_back("render");
        if (s.group != SettingGroup::Outputs && s.group != SettingGroup::Shading) commands.push_back("matrix");
        const std::string text = s.default_text();
        nlohmann::json default_value = text.empty() ? nlohmann::json() : s.value(RenderArgs{});
        list.push_back(flag_json(s.name, s.help, s.check, default_value, commands));
    }
    std::vector<std::string> seen;
    for (const MethodEntry* m : methods())
        for (const MethodFlag& f : m->flags) {
            if (std::find(seen.begin(), seen.end(), f.name) != seen.end()) continue;
            seen.push_back(f.name);
            list.push_back(flag_json(f.name, f.help, f.check, json_of(f.check, f.default_text), {"render"}));
        }
    return list;
}

}  // namespace mrcs
