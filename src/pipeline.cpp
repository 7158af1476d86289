#include "mrcs/pipeline.h"

#include "mrcs/compare.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"
#include "mrcs/output_paths.h"
#include "mrcs/overlay.h"
#include "mrcs/passes.h"
#include "mrcs/progress.h"
#include "mrcs/render_observer.h"
#include "mrcs/tev.h"
#include "mrcs/threading.h"

namespace mrcs {

void check_render_resources(const Scene& scene, const ImageCamera& camera, const RenderSettings& settings,
                            const Method& method, const RenderOutputs& outputs) {
    const int threads = active_threads();
    const double pixels = static_cast<double>(camera.width()) * camera.height();
    MemoryEstimate memory;
    // The radiance, the image, its emission layer, the EXR's interleaved channels (RGB, emission
    // and the AOVs' seven) and the PNG; the reference and its emission layer when there is one.
    const double aov_channels = outputs.aovs ? 7 + (settings.edge_spp > 0 ? 1 : 0) : 0;
    const double exr_channels = 6 + aov_channels;
    double per_pixel = 3 * sizeof(Color) + exr_channels * sizeof(float) + aov_channels * sizeof(float) + 3;
    if (!outputs.reference.empty()) per_pixel += 2 * sizeof(Color) + 16 * sizeof(float);
    memory.add("images", pixels * per_pixel, kImageFlags);
    double vpls = 0.0;
    if (method.entry().input == MethodInput::Vpls) {
        const VplOptions vpl = settings.vpl_options();
        vpls = vpl_count_bound(scene, vpl, settings.has_sky());
        memory.add("VPLs", vpl_memory(vpls, vpl, threads), kVplFlags);
        memory.add("gather points", gather_memory(camera.width(), camera.height(), settings.spp, settings.edge_spp), kGatherFlags);
    }
    method.add_memory(RunSize{pixels, vpls, threads}, memory);
    check_resources(vpls, memory, settings.limits);
}

std::unique_ptr<Method> validate_render(const RenderSettings& settings, const RenderOutputs& outputs,
                                        const std::string& made_folder) {
    std::unique_ptr<Method> method;
    try {
        method = make_method(settings, outputs);
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {  // what a method refuses when it reads its flags is their wording
        throw UsageError(e.what());
    }
    const bool sized = settings.width > 0 || settings.height > 0;
    const glm::ivec2 size = image_size(settings, sized ? std::nullopt : gltf_image_size(settings.scene));
    method->check_run(size.x, size.y, outputs, made_folder);
    return method;
}

namespace {

ImageLayer rgb_layer(const std::string& name, const std::vector<Color>& values) {
    ImageLayer layer{name, 3, {}};
    layer.data.reserve(3 * values.size());
    for (const Color& c : values)
        for (int k = 0; k < 3; ++k) layer.data.push_back(c[k]);
    return layer;
}

// 1 where a sparse reference traced a pixel, 0 elsewhere, in R, G and B alike as the emission
// layer is stored, so that every reader of layers reads it.
ImageLayer sampled_layer(size_t pixels, const std::vector<uint32_t>& sampled) {
    std::vector<Color> mask(pixels, Color(0.0f));
    for (uint32_t p : sampled) mask[p] = Color(1.0f);
    return rgb_layer("sampled", mask);
}

std::vector<ImageLayer> aov_layers(const GatherPoints& g) {
    ImageLayer depth{"depth", 1, {g.depth.begin(), g.depth.end()}};
    std::vector<ImageLayer> layers{rgb_layer("albedo", g.albedo), rgb_layer("normal", g.normal), depth};
    // With --edge-spp: 1 where the pixel took --edge-spp samples, to see what the detector marked.
    if (!g.sampling.edge.empty()) layers.push_back({"edge", 1, {g.sampling.edge.begin(), g.sampling.edge.end()}});
    return layers;
}

// The emission seen directly and, with --aovs, the AOVs: what the gather points know before shading.
std::vector<ImageLayer> gather_layers(const GatherPoints& g, bool aovs) {
    std::vector<ImageLayer> layers{rgb_layer("emission", g.emission)};
    if (aovs)
        for (ImageLayer& layer : aov_layers(g)) layers.push_back(std::move(layer));
    return layers;
}

// One pass: the whole render unless --passes, --time-budget or --resume make it progressive.
RenderResult render_single(const RenderSettings& settings, const RenderOutputs& out, RenderCache& cache,
                           const Ranks& ranks) {
    const std::unique_ptr<Method> method = validate_render(settings, out);
    RenderObserver* const observer = ranks.root() ? current_observer() : nullptr;
    RenderResult r;
    const Ranks::Traffic traffic_before = ranks.traffic();
    PreparedInput in = prepare(
        settings, method->entry().input == MethodInput::Vpls,
        [&](const Scene& scene, const ImageCamera& camera) { check_render_resources(scene, camera, settings, *method, out); },
        cache, ranks);
    const int width = in.width(), height = in.height();
    nlohmann::json& report = r.report;
    report = {{"scene", settings.scene}, {"width", width}, {"height", height},
              {"method", method->entry().name}, {"parameters", settings.to_json(*method)}};
    if (observer) {
        std::vector<ImageLayer> known;  // the gather points' layers, there before any light is
        if (in.gather) known = gather_layers(*in.gather, out.aovs);
        observer->begin(width, height, known);
    }
    MethodResult result = method->render(in, out);
    if (in.gather) report.update(to_json(in.gather->sampling, static_cast<size_t>(width) * height));
    report.update(result.report);
    r.timings = in.timings;
    r.timings += result.timings;
    // What the ranks spent passing work and results (the last collective of the run).
    const Ranks::Traffic traffic = ranks.traffic();
    report["ranks"] = ranks.size();
    report["communication"] = {{"seconds", ranks.max(traffic.seconds - traffic_before.seconds)},
                               {"bytes_sent", ranks.sum(traffic.bytes_sent - traffic_before.bytes_sent)}};
    if (!ranks.root()) return r;  // the root holds the image
    r.image = std::move(result.image);
    const Image& image = r.image;
    if (!image.all_finite()) throw Error("internal: the image has NaN or infinite pixels; nothing written");
    if (!out.reference.empty() && !result.measured) {
        const Reference reference =
            read_reference(out.reference, MeasureOptions{out.include_emitters, out.allow_nonfinite}, width, height);
        // The render's own emission too: at several samples a pixel it sees more of the emitters.
        const Image emission(width, height, result.emission);
        report["error"] = to_json(reference.measure(image, &emission));
        report["error"]["reference"] = out.reference;
        report["error"]["emitters_excluded"] = !out.include_emitters;
    }
    r.layers.push_back(rgb_layer("emission", result.emission));
    if (!result.sampled.empty()) r.layers.push_back(sampled_layer(image.pixels.size(), result.sampled));
    if (out.aovs && in.gather)
        for (ImageLayer& layer : aov_layers(*in.gather)) r.layers.push_back(std::move(layer));
    if (observer) observer->image_done(image, r.layers);
    if (!out.overlay.empty()) {
        static const std::vector<uint32_t> no_marks;
        static const std::vector<int32_t> no_regions;
        const auto* marked = find_extra<std::vector<uint32_t>>(result.extras, kMarkedExtra);
        const auto* regions = find_extra<std::vector<int32_t>>(result.extras, kRegionsExtra);
        r.overlay = draw_vpl_overlay(image, out.exposure, in.camera, in.vpls->vpls, marked ? *marked : no_marks,
                                     regions ? *regions : no_regions);
    }

    report["threads"] = active_threads();
    report.update(platform_json(in.scene->tracer->embree()));
    report["seed"] = settings.seed;
    report["lights"] = light_counts(in.scene->scene, in.sky.get());
    report["vpls"] = in.vpls->vpls.size();
    report["vpls_per_level"] = in.vpls->per_level;
    report["shadow_rays"] = result.rays.to_json();
    r.timings.total = r.total.seconds();
    report["timings"] = r.timings.to_json();
    report["reused"] = in.reused;
    // What a VPL set and gather points are keyed by (settings.h): equal exactly where two runs can share them.
    report["cache_keys"] = {{"vpls", in.gather ? nlohmann::json(in.vpl_key) : nlohmann::json()},
                            {"gather_points", in.gather ? nlohmann::json(in.gather_key) : nlohmann::json()}};
    report["mrays_per_s"] = mrays_per_second(result.rays, r.timings);
    const dvec3 mean = image.mean();
    report["mean_radiance"] = {mean.x, mean.y, mean.z};
    report.update(out.extra_report);
    r.extras = std::move(result.extras);
    if (in.gather && out.on_pass && ranks.root())  // a VPL render is one pass
        out.on_pass(PassUpdate{0, 1, r.image, single_pass_entry(*method, report)});
    return r;
}

}  // namespace

RenderResult render(const RenderSettings& settings, const RenderOutputs& out, RenderCache& cache, const Ranks& ranks) {
    validate_render(settings, out);  // before a viewer is asked to show anything
    // --tev: the root shows the render as it goes (its loops report to the observer of this thread).
    std::unique_ptr<TevObserver> tev;
    if (!out.tev.empty() && ranks.root())
        tev = std::make_unique<TevObserver>(out.tev, out.tev_name.empty() ? out.exr : out.tev_name);
    const ObserverScope watched(tev ? tev.get() : current_observer());
    if (settings.progressive()) return render_passes(settings, out, cache, ranks, render_single);
    return render_single(settings, out, cache, ranks);
}

nlohmann::json write_render(RenderResult& r, const RenderOutputs& out) {
    throw_if_stopped();  // a render stopped after its last loop writes nothing either
    check_render_outputs(out);  // none is written unless all can be (Python's save checks here)
    nlohmann::json& report = r.report;
    write_exr(out.exr, r.image, r.layers, r.exr_attributes);
    const std::string png = preview_path(out);
    write_preview_png(png, r.image, out.exposure);
    if (!out.overlay.empty()) write_png(out.overlay, r.image.width, r.image.height, r.overlay);
    r.timings.total = r.total.seconds();
    report["timings"] = r.timings.to_json();
    report["outputs"] = {{"exr", out.exr}, {"png", png}};
    if (!out.overlay.empty()) report["outputs"]["overlay"] = out.overlay;
    const std::string report_file = report_path(out);
    report["outputs"]["report"] = report_file;
    write_json(report_file, report);  // last: a report on disk means every other output is complete
    return report;
}

nlohmann::json run_render(const RenderSettings& settings, const RenderOutputs& out, RenderCache& cache,
                          const Ranks& ranks) {
    if (ranks.root()) check_render_outputs(out);  // the root writes them
    RenderResult r = render(settings, out, cache, ranks);
    if (!ranks.root()) return r.report;  // the root writes every output
    return write_render(r, out);
}

}  // namespace mrcs
