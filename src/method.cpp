#include "mrcs/method.h"

#include "mrcs/bias_compensation.h"
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/image_io.h"
#include "mrcs/log.h"
#include "mrcs/render_observer.h"

#include <cmath>

namespace mrcs {

void finish_vpl_render(const PreparedInput& in, const std::vector<Vpl>& lights, std::vector<dvec3>& radiance,
                       MethodResult& result) {
    finish_vpl_render(in, {&lights}, std::vector<uint32_t>(in.gather->size(), 0), radiance, result);
}

void finish_vpl_render(const PreparedInput& in, const LightSets& sets,
                       const std::vector<uint32_t>& set_of_point, std::vector<dvec3>& radiance, MethodResult& result) {
    const GatherPoints& g = *in.gather;
    if (in.settings.bias_compensation) {
        Stopwatch time;
        const CompensationResult c =
            compensate_bias(*in.scene->tracer, in.scene->scene, g, sets, set_of_point,
                            CompensationOptions{in.clamp, in.settings.vpl.levels, in.settings.seed}, true, in.ranks);
        if (in.ranks.root())
            for (size_t i = 0; i < g.size(); ++i) radiance[g.pixel[i]] += c.value[i];
        result.timings.compensation = time.seconds();
        result.rays.compensation = c.rays;
    }
    if (in.ranks.root()) result.image = to_image(in.width(), in.height(), radiance, &g.emission);
    result.emission = g.emission;
}

nlohmann::json seed_study(const PreparedInput& in, const RenderOutputs& out, uint64_t first_seed, int seeds,
                          const Image& first, const std::function<std::vector<dvec3>(uint64_t seed)>& estimate) {
    const GatherPoints& g = *in.gather;
    const Ranks& ranks = in.ranks;
    const ObserverScope not_the_image(nullptr);  // the full render and the other seeds' estimates
    Stopwatch time;
    Reference reference;
    if (out.reference.empty()) {
        const FullRenderResult full = render_full(*in.scene->tracer, g, in.vpls->vpls, ShadingOptions{in.clamp}, true, ranks);
        if (ranks.root()) reference.image = to_image(g.width, g.height, full.radiance, &g.emission);
        if (!out.include_emitters) reference.emission = Image(g.width, g.height, g.emission);
        reference.options.include_emitters = out.include_emitters;
    } else if (ranks.root()) {
        reference = read_reference(out.reference, MeasureOptions{out.include_emitters, out.allow_nonfinite}, g.width, g.height);
    }
    const Image emission(g.width, g.height, g.emission);  // every seed's: what its gather points see
    std::vector<double> errors;
    if (ranks.root()) errors.push_back(reference.measure(first, &emission).relative_rmse);
    std::vector<uint64_t> used{first_seed};
    for (int k = 1; k < seeds; ++k) {
        const uint64_t seed = first_seed + static_cast<uint64_t>(k);
        const std::vector<dvec3> radiance = estimate(seed);
        if (ranks.root())
            errors.push_back(reference.measure(to_image(g.width, g.height, radiance, &g.emission), &emission).relative_rmse);
        used.push_back(seed);
    }
    if (!ranks.root()) return nullptr;
    double mean = 0.0, var = 0.0;
    for (double e : errors) mean += e / errors.size();
    for (double e : errors) var += (e - mean) * (e - mean) / std::max<size_t>(1, errors.size() - 1);
    log_info(formatted("relative RMSE over %d %s seeds: %.4f +- %.4f", seeds, in.settings.method.c_str(), mean,
                       std::sqrt(var)));
    return {{"mrcs_seeds", used}, {"relative_rmse", errors}, {"mean", mean}, {"std", std::sqrt(var)},
            {"seconds", time.seconds()}};
}

}  // namespace mrcs
