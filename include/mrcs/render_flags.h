// The flags of the commands that render a scene, bound straight to the library's settings, so
// `render`, `batch` (whose study keys are these flags), `bench` and Python share one definition;
// the methods' own flags come from the registry (method.h), grouped by method in --help.
#pragma once

#include "mrcs/flag_checks.h"
#include "mrcs/render_settings.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace mrcs {

// Everything `mrcs render` takes.
struct RenderArgs {
    RenderSettings settings;
    RenderOutputs outputs;
    int threads = 0;
};

// A check as CLI11 runs it.
CLI::Validator validator(const FlagCheck& check);

// The scene, image and sampling flags: scene, --width, --height, --camera, --spp, --edge-spp, --seed,
// --threads.
void add_scene_flags(CLI::App& app, RenderSettings& settings, int& threads);
// The VPL flags: --levels, --area-samples, --hemicube, --jitter, --vpl-weights, --vpl-sampling,
// --clamp-distance, --sun-grid and the sky's.
void add_vpl_flags(CLI::App& app, RenderSettings& settings);
// The sky flags: --env, --env-color, --env-scale, --env-lights, --env-grid.
void add_sky_flags(CLI::App& app, RenderSettings& settings);
// The flags of these methods (each once, in a group named after the methods that take it).
void add_method_flags(CLI::App& app, RenderSettings& settings, const std::vector<std::string>& methods);
// The resource guard's flags: --max-memory, --max-vpls.
void add_resource_flags(CLI::App& app, ResourceLimits& limits);
// Every flag of `mrcs render`: --method and the flags of every method among them.
void add_render_flags(CLI::App& app, RenderArgs& args);

}  // namespace mrcs
