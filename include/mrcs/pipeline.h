// The render pipeline every front end shares (the CLI's render, batch studies, Python):
// settings -> method (the registry) -> prepared input -> image, report and files.
#pragma once

#include "mrcs/method.h"
#include "mrcs/prepare.h"
#include "mrcs/ranks.h"
#include "mrcs/render_settings.h"

#include <nlohmann/json.hpp>

namespace mrcs {

// The resource guard of a render (resource_guard.h): its images, the VPL set and gather points of a
// method that renders from them, and the method's own share; refuses what the machine cannot hold.
void check_render_resources(const Scene& scene, const ImageCamera& camera, const RenderSettings& settings,
                            const Method& method, const RenderOutputs& outputs);

// Renders, writes every output atomically and returns the report as written (docs/DESIGN.md section 7).
// Throws Error on bad input. Every rank calls it alike: they share the work, the root writes the
// files and returns the whole report (the others return theirs, unwritten and partial).
nlohmann::json run_render(const RenderSettings& settings, const RenderOutputs& outputs, RenderCache& cache,
                          const Ranks& ranks = Ranks::world());

}  // namespace mrcs
