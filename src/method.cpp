#include "mrcs/method.h"

#include "mrcs/bias_compensation.h"

namespace mrcs {

void finish_vpl_render(const PreparedInput& in, const std::vector<Vpl>& lights, std::vector<dvec3>& radiance,
                       MethodResult& result) {
    const GatherPoints& g = *in.gather;
    if (in.settings.bias_compensation) {
        Stopwatch time;
        const CompensationResult c =
            compensate_bias(*in.scene->tracer, in.scene->scene, g, lights,
                            CompensationOptions{in.clamp, in.settings.vpl.levels, in.settings.seed}, true, in.ranks);
        if (in.ranks.root())
            for (size_t i = 0; i < g.size(); ++i) radiance[g.pixel[i]] += c.value[i];
        result.timings.compensation = time.seconds();
        result.rays.compensation = c.rays;
    }
    if (in.ranks.root()) result.image = to_image(in.width(), in.height(), radiance, &g.emission);
    result.emission = g.emission;
}

}  // namespace mrcs
