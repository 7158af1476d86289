#include "mrcs/full_renderer.h"

#include "mrcs/progress.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace mrcs {

int build_shadow_packet(const RayTracer& tracer, const GatherPoints& g, const uint32_t* points, uint32_t lanes,
                        const Vpl& vpl, float clamp2, ShadowPacket& packet, Color contribution[ShadowPacket::kLanes]) {
    int active = 0;
    for (uint32_t l = 0; l < ShadowPacket::kLanes; ++l) {
        const uint32_t i = l < lanes ? points[l] : 0;
        if (l < lanes) contribution[l] = unshadowed_contribution(vpl, g.position[i], g.shading_normal[i], g.weight[i], clamp2);
        if (l >= lanes || is_black(contribution[l])) {
            packet.kill(static_cast<int>(l));
            continue;
        }
        const RayTracer::Segment seg = shadow_segment(tracer, g.position[i], g.geometric_normal[i], vpl);
        packet.set(static_cast<int>(l), seg.origin, seg.direction, seg.tfar);
        ++active;
    }
    return active;
}

FullRenderResult render_full(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                             const ShadingOptions& options, bool show_progress, const Ranks& ranks) {
    return render_light_sets(tracer, g, {vpls}, std::vector<uint32_t>(g.size(), 0), options, show_progress, ranks);
}

FullRenderResult render_light_sets(const RayTracer& tracer, const GatherPoints& g, const std::vector<std::vector<Vpl>>& sets,
                                   const std::vector<uint32_t>& set_of_point, const ShadingOptions& options,
                                   bool show_progress, const Ranks& ranks) {
    const float clamp2 = options.clamp_distance * options.clamp_distance;
    const std::vector<size_t> tiles = ranks.owned(g.tiles());
    std::vector<dvec3> point_sum(g.size(), dvec3(0.0));  // per gather point, in tile order
    std::vector<uint64_t> tile_rays(tiles.size(), 0);
    Progress progress("full render", show_progress ? tiles.size() : 0);

    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t k) {
        const uint32_t begin = g.tile_begin[tiles[k]], end = g.tile_begin[tiles[k] + 1];
        // The tile's points grouped by set, in gather order within each: one set keeps the tile's order.
        std::vector<uint32_t> points(end - begin);
        std::iota(points.begin(), points.end(), begin);
        std::stable_sort(points.begin(), points.end(),
                         [&](uint32_t a, uint32_t b) { return set_of_point[a] < set_of_point[b]; });
        ShadowPacket packet(tracer.packet_width());
        Color contribution[ShadowPacket::kLanes];
        uint64_t rays = 0;
        for (size_t run = 0; run < points.size();) {
            size_t run_end = run;
            while (run_end < points.size() && set_of_point[points[run_end]] == set_of_point[points[run]]) ++run_end;
            for (const Vpl& vpl : sets[set_of_point[points[run]]]) {
                for (size_t p0 = run; p0 < run_end; p0 += ShadowPacket::kLanes) {
                    const uint32_t lanes = static_cast<uint32_t>(std::min<size_t>(ShadowPacket::kLanes, run_end - p0));
                    const uint32_t* lane_points = points.data() + p0;
                    const int active = build_shadow_packet(tracer, g, lane_points, lanes, vpl, clamp2, packet, contribution);
                    if (active == 0) continue;
                    rays += active;
                    tracer.occluded(packet);
                    for (uint32_t l = 0; l < lanes; ++l)
                        if (packet.active(l) && !packet.occluded(l)) point_sum[lane_points[l]] += dvec3(contribution[l]);
                }
            }
            run = run_end;
        }
        tile_rays[k] = rays;
        if (show_progress) progress.advance();
    });
    FullRenderResult result;
    for (uint64_t r : tile_rays) result.shadow_rays += r;
    result.shadow_rays = ranks.sum(result.shadow_rays);
    ranks.gather_ranges(point_sum, g.tile_begin);
    if (ranks.root()) result.radiance = sum_per_pixel(g, point_sum);
    return result;
}

std::vector<dvec3> sum_per_pixel(const GatherPoints& g, const std::vector<dvec3>& point_values) {
    std::vector<dvec3> radiance(static_cast<size_t>(g.width) * g.height, dvec3(0.0));
    for (size_t i = 0; i < g.size(); ++i) radiance[g.pixel[i]] += point_values[i];
    return radiance;
}

}  // namespace mrcs
