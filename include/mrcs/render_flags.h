// The flags of the commands that render a scene, bound straight to the library's settings, so
// `render`, `batch` (whose study keys are these flags) and `bench` share one definition.
#pragma once

#include "mrcs/pipeline.h"

#include <CLI/CLI.hpp>

namespace mrcs::cli {

// Everything `mrcs render` takes.
struct RenderArgs {
    RenderSettings settings;
    RenderOutputs outputs;
    int threads = 0;
};

// A float flag's check: finite (no NaN, no infinity) and within [lo, hi].
CLI::Validator finite_range(double lo, double hi);
// A whole-number flag's check: an integer within [lo, hi] (no fraction, no NaN, no wrap-around).
CLI::Validator whole_range(int64_t lo, int64_t hi);

// The scene, image and sampling flags: scene, --width, --height, --camera, --spp, --seed, --threads.
void add_scene_flags(CLI::App& app, RenderSettings& settings, int& threads);
// The VPL flags: --levels, --area-samples, --hemicube, --jitter, --vpl-weights, --vpl-sampling,
// --clamp-distance, --sun-grid and the sky's.
void add_vpl_flags(CLI::App& app, RenderSettings& settings);
// The sky flags: --env, --env-color, --env-scale, --env-lights, --env-grid.
void add_sky_flags(CLI::App& app, RenderSettings& settings);
// The MRCS flags (--columns serves --method random too).
void add_mrcs_flags(CLI::App& app, RenderSettings& settings);
// The resource guard's flags: --max-memory, --max-vpls.
void add_resource_flags(CLI::App& app, ResourceLimits& limits);
// Every flag of `mrcs render`.
void add_render_flags(CLI::App& app, RenderArgs& args);

// Prints the one-paragraph summary of a render's report on stdout.
void print_render_summary(const nlohmann::json& report);

}  // namespace mrcs::cli
