// What a render is asked for: the settings that shape its image, as the render command's flags
// give them, and where its files go.
#pragma once

#include "mrcs/brdf.h"
#include "mrcs/method_flags.h"
#include "mrcs/resource_guard.h"
#include "mrcs/vpl.h"

#include <nlohmann/json.hpp>

#include <any>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace mrcs {

class Method;

// Every choice that shapes a render's image, as the render command's flags give it. The flags that
// set these fields, their checks, defaults, report entries and cache keys are described once, in
// settings.h.
struct RenderSettings {
    std::string scene;
    int width = 0, height = 0;  // 0: the scene's extras.image_size, else 512 (height 0: as width)
    std::string camera = "0";  // an index in the order of the camera nodes, or a name
    int spp = 1;
    int edge_spp = 0;  // samples of the pixels that straddle an edge (edge_sampling.h); 0: off
    uint64_t seed = 1;
    MaterialModel materials = MaterialModel::Gltf;  // how the surfaces reflect (docs/DESIGN.md, Materials)

    VplOptions vpl;                // its seed is `seed`
    double clamp_distance = 0.02;  // fraction of the scene's bounding-box diagonal
    bool bias_compensation = false;  // add back what the clamp removes (VPL methods only)

    // The sky (docs/DESIGN.md section 8): a lat-long EXR or HDR file, or a constant colour; neither: none.
    std::string env;
    std::vector<double> env_color;  // R, G, B
    double env_scale = 1.0;
    bool has_sky() const { return !env.empty() || !env_color.empty(); }

    std::string method = "full";   // a name in the registry (method.h)
    MethodFlagValues method_flags;  // that method's own flags, as given
    ResourceLimits limits;          // never changes the image: not in to_json()
    // The flags given explicitly (the command line, a study's keys, Python's keywords), by name,
    // even where equal to the default: a method refuses those it does not read (make_method).
    std::set<std::string> given;

    VplOptions vpl_options() const;
    // The parameters under their flag names (`area-samples`, `row-estimator`, ...), resolved: the
    // shared ones that the method reads (settings.h) and the method's own.
    nlohmann::json to_json(const Method& method) const;
};

// What a method hands back beyond its image, by name (a method's header names its own and their
// types): the VPLs the overlay rings (`marked`, std::vector<uint32_t>), the region each pixel is
// tinted as (`regions`, std::vector<int32_t>), MRCS's reduced matrix (`reduced_matrix`).
using MethodExtras = std::map<std::string, std::any>;

// The extra of that name and type, or null.
template <class T>
const T* find_extra(const MethodExtras& extras, const std::string& name) {
    const auto it = extras.find(name);
    return it == extras.end() ? nullptr : std::any_cast<T>(&it->second);
}

// Where a render's files go and what extras it computes.
struct RenderOutputs {
    std::string exr = "render.exr";
    std::string png, report;  // default: the EXR's name with .png / .json
    std::string overlay;
    std::set<std::string> keep;  // the costly extras (MethodExtras) to keep in memory, by name (Python's)
    float exposure = 0.0f;
    bool aovs = false;
    std::string reference;  // an EXR to measure the image against (docs/DESIGN.md section 5)
    bool include_emitters = false;
    bool allow_nonfinite = false;  // --reference: NaN and infinite pixels counted and left out, not an error
    nlohmann::json extra_report = nlohmann::json::object();  // merged into the report (a study's run)
};

// Everything `mrcs render` takes.
struct RenderArgs {
    RenderSettings settings;
    RenderOutputs outputs;
    int threads = 0;
};

}  // namespace mrcs
