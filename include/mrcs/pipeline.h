// The render pipeline every front end shares (the CLI's render, batch studies, Python):
// settings -> method (the registry) -> prepared input -> image, report and files.
#pragma once

#include "mrcs/image_io.h"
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

// Everything a render can be refused for before any work (docs/DESIGN.md sections 6 and 9): its
// method made from the settings (a bad flag value, a flag the method does not take: a UsageError)
// and the method's own checks at the image size (the settings', else the scene file's
// extras.image_size, read from its header alone) and of its outputs (Method::check_run, with
// made_folder as check_output_path takes it). render() calls it first; a study calls it for every
// run, with check_render_outputs, before its first render.
std::unique_ptr<Method> validate_render(const RenderSettings& settings, const RenderOutputs& outputs,
                                        const std::string& made_folder = {});

// A render held in memory: everything run_render writes, before it is written.
struct RenderResult {
    Image image;
    // The EXR's extra layers: emission, a sparse reference's sampled, albedo, normal and depth with
    // --aovs (and edge with --edge-spp).
    std::vector<ImageLayer> layers;
    std::vector<uint8_t> overlay;    // the --overlay PNG's pixels; empty without it
    Timings timings;                 // total: up to now
    Stopwatch total;                 // since the render started
    nlohmann::json report;           // as written, but for `outputs` and the total time
    MethodExtras extras;             // the method's (MethodResult::extras)
    ExrAttributes exr_attributes;    // the EXR header's (a progressive render's passes, passes.h)
};

// Renders (with --reference, measures the image) and writes nothing but what the method itself
// writes (its own output flags: MRCS's --rows-out, Lightcuts' --cut-map). Throws Error on bad input. Every rank calls it alike: they
// share the work, and the root's result holds the image and the whole report (the others' hold
// their partial reports alone).
RenderResult render(const RenderSettings& settings, const RenderOutputs& outputs, RenderCache& cache,
                    const Ranks& ranks = Ranks::world());

// Checks the outputs (check_render_outputs), then writes the EXR, the PNG, the overlay and, last, the
// report, each atomically (docs/DESIGN.md section 7), and returns the report as written: the
// result's, with `outputs` and the total time.
nlohmann::json write_render(RenderResult& result, const RenderOutputs& outputs);

// check_render_outputs() before any work, render() and, on the root, write_render(); the report as
// written (the other ranks': theirs).
nlohmann::json run_render(const RenderSettings& settings, const RenderOutputs& outputs, RenderCache& cache,
                          const Ranks& ranks = Ranks::world());

}  // namespace mrcs
