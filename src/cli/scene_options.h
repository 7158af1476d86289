// Flags shared by the commands that render a scene, and the steps every such command starts with.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/full_renderer.h"
#include "mrcs/mrcs.h"
#include "mrcs/report.h"
#include "mrcs/vpl.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace mrcs::cli {

struct SceneArgs {
    std::string scene;
    int width = 0, height = 0;  // 0: the scene's extras.image_size, else 512
    std::string camera = "0";  // an index or a name
    int spp = 1;
    uint64_t seed = 1;
    int threads = 0;
};

struct VplArgs {
    VplOptions vpl;
    std::string weights = "formfactor", sampling = "hemicube";
    float clamp_distance = 0.02f;  // fraction of the scene's bounding-box diagonal
};

struct MrcsArgs {
    int rows = 300, columns = 900, phase1 = -1;
    std::string phase1_method = "sampling", estimator = "point", block_samples = "4";
    int64_t mrcs_seed = -1;  // -1: --seed
};

void add_scene_flags(CLI::App& app, SceneArgs& args);
void add_vpl_flags(CLI::App& app, VplArgs& args);
void add_mrcs_flags(CLI::App& app, MrcsArgs& args);

// A scene ready to render: loaded, its BVH built and its camera placed.
struct LoadedScene {
    Scene scene;
    std::unique_ptr<RayTracer> tracer;
    std::unique_ptr<ImageCamera> camera;
    float diagonal = 0.0f;
};

// Loads the scene and builds its BVH, timing both into `timings`; warnings go to stderr.
LoadedScene load_scene(const SceneArgs& args, Timings& timings);
// The VPL options with the string flags resolved and the seed applied.
VplOptions resolve_vpl_options(const VplArgs& args, uint64_t seed);
ShadingOptions shading_options(const VplArgs& args, const LoadedScene& scene);
// The MRCS options with the string flags resolved; `seed` is the run's --seed.
MrcsOptions resolve_mrcs_options(const MrcsArgs& args, uint64_t seed);
// Every VPL and scene parameter, for the report.
nlohmann::json parameters_json(const SceneArgs& scene, const VplArgs& vpl);
nlohmann::json parameters_json(const MrcsArgs& mrcs, const MrcsOptions& resolved);

}  // namespace mrcs::cli
