// What a render is asked for: the settings that shape its image, as the render command's flags
// give them, and where its files go.
#pragma once

#include "mrcs/method_flags.h"
#include "mrcs/resource_guard.h"
#include "mrcs/vpl.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace mrcs {

class Method;

// Every choice that shapes a render's image, as the render command's flags give it.
struct RenderSettings {
    std::string scene;
    int width = 0, height = 0;  // 0: the scene's extras.image_size, else 512 (height 0: as width)
    std::string camera = "0";  // an index in the order of the camera nodes, or a name
    int spp = 1;
    int edge_spp = 0;  // samples of the pixels that straddle an edge (edge_sampling.h); 0: off
    uint64_t seed = 1;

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

    VplOptions vpl_options() const;
    // The parameters under their flag names (`area-samples`, `row-estimator`, ...), resolved: the
    // shared ones (the VPL flags for a method that renders from VPLs) and the method's own.
    nlohmann::json to_json(const Method& method) const;
};

// MRCS's reduced matrix and clustering in memory (Python's reduced_matrix): what --rows-out and
// --clusters-out write.
struct ReducedMatrixData {
    size_t blocks = 0, vpls = 0;
    std::vector<float> rows;   // blocks x VPLs x RGB, the layout of A
    nlohmann::json clusters;  // cluster_of_vpl, representatives, row_pixels, column_norms
};

// Where a render's files go and what extras it computes.
struct RenderOutputs {
    std::string exr = "render.exr";
    std::string png, report;  // default: the EXR's name with .png / .json
    std::string overlay, rows_out, clusters_out;
    std::shared_ptr<ReducedMatrixData> reduced_matrix;  // where MRCS keeps them in memory, if given
    float exposure = 0.0f;
    bool aovs = false;
    std::string reference;  // an EXR to measure the image against (docs/DESIGN.md section 5)
    bool include_emitters = false;
    bool allow_nonfinite = false;  // --reference: NaN and infinite pixels counted and left out, not an error
    nlohmann::json extra_report = nlohmann::json::object();  // merged into the report (a study's run)
};

}  // namespace mrcs
