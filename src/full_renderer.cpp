#include "mrcs/full_renderer.h"

#include "mrcs/progress.h"

#include <tbb/parallel_for.h>

#include <atomic>

namespace mrcs {

int build_shadow_packet(const RayTracer& tracer, const GatherPoints& g, uint32_t first, uint32_t lanes,
                        const Vpl& vpl, float clamp2, ShadowPacket16& packet, Color contribution[16]) {
    int active = 0;
    for (uint32_t l = 0; l < 16; ++l) {
        packet.valid[l] = 0;
        if (l >= lanes) continue;
        const uint32_t i = first + l;
        contribution[l] = unshadowed_contribution(vpl, g.position[i], g.shading_normal[i], g.weight[i], clamp2);
        if (is_black(contribution[l])) continue;
        const RayTracer::Segment seg = shadow_segment(tracer, g.position[i], g.geometric_normal[i], vpl);
        set_lane(packet, static_cast<int>(l), seg.origin, seg.direction, seg.tfar);
        ++active;
    }
    return active;
}

FullRenderResult render_full(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                             const ShadingOptions& options, bool show_progress) {
    FullRenderResult result;
    result.radiance.assign(static_cast<size_t>(g.width) * g.height, dvec3(0.0));
    const float clamp2 = options.clamp_distance * options.clamp_distance;
    std::vector<uint64_t> tile_rays(g.tiles(), 0);
    Progress progress("full render", show_progress ? g.tiles() : 0);

    tbb::parallel_for(size_t(0), g.tiles(), [&](size_t t) {
        const uint32_t begin = g.tile_begin[t], end = g.tile_begin[t + 1];
        std::vector<dvec3> sum(end - begin, dvec3(0.0));
        ShadowPacket16 packet;
        Color contribution[16];
        uint64_t rays = 0;
        for (const Vpl& vpl : vpls) {
            for (uint32_t p0 = begin; p0 < end; p0 += 16) {
                const uint32_t lanes = std::min<uint32_t>(16, end - p0);
                const int active = build_shadow_packet(tracer, g, p0, lanes, vpl, clamp2, packet, contribution);
                if (active == 0) continue;
                rays += active;
                tracer.occluded16(packet);
                for (uint32_t l = 0; l < lanes; ++l)
                    if (packet.valid[l] && packet.tfar[l] >= 0.0f) sum[p0 + l - begin] += dvec3(contribution[l]);
            }
        }
        for (uint32_t i = begin; i < end; ++i) result.radiance[g.pixel[i]] += sum[i - begin];
        tile_rays[t] = rays;
        if (show_progress) progress.advance();
    });
    for (uint64_t r : tile_rays) result.shadow_rays += r;
    return result;
}

}  // namespace mrcs
