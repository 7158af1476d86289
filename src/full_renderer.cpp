#include "mrcs/full_renderer.h"

#include "mrcs/progress.h"
#include "mrcs/render_observer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <numeric>

namespace mrcs {

PacketPoints::PacketPoints(const GatherPoints& g, const uint32_t* points, uint32_t count)
    : lanes(count), glossy(false) {
    for (uint32_t l = 0; l < kLanes; ++l) {
        const bool point = l < count;
        const uint32_t i = point ? points[l] : 0;
        for (int c = 0; c < 3; ++c) {
            position[c][l] = point ? g.position[i][c] : 0.0f;
            shading_normal[c][l] = point ? g.shading_normal[i][c] : 0.0f;
            geometric_normal[c][l] = point ? g.geometric_normal[i][c] : 0.0f;
            weight[c][l] = point ? g.weight[i][c] : 0.0f;
            glossy_lanes.outgoing[c][l] = point ? g.outgoing[i][c] : 0.0f;
        }
        glossy_lanes.brdf[l] = point ? g.glossy(i) : nullptr;
        glossy |= glossy_lanes.brdf[l] != nullptr;
    }
}

namespace {

// The contributions, then the rays: loops over the sixteen lanes with no branch, reading arrays
// and writing local ones, which the compiler vectorises.
template <Vpl::Kind K>
int build_packet_of(const RayTracer& tracer, const PacketPoints& p, const Vpl& vpl, float clamp2, ShadowPacket& packet,
                    PacketContributions& contribution) {
    unshadowed_contributions<K>(vpl, p.position, p.shading_normal, p.weight, clamp2, contribution.rgb,
                                p.glossy ? &p.glossy_lanes : nullptr);
    // The lanes to trace (valid: -1), decided once for the early out, the rays and the count.
    ShadowPacket::Lanes rays;
    int any = 0;
    for (int l = 0; l < ShadowPacket::kLanes; ++l) {
        const Color c(contribution.rgb[0][l], contribution.rgb[1][l], contribution.rgb[2][l]);
        rays.valid[l] = -static_cast<int>((static_cast<uint32_t>(l) < p.lanes) & !is_black(c));
        any |= rays.valid[l];
    }
    if (!any) {  // nothing to trace: no ray computed, none handed to Embree
        packet.deactivate_all();
        return 0;
    }
    const Vpl light = vpl;  // local copies: no store to `rays` can change them
    const float epsilon = tracer.epsilon();
    for (int l = 0; l < ShadowPacket::kLanes; ++l) {
        const vec3 x(p.position[0][l], p.position[1][l], p.position[2][l]);
        const vec3 ng(p.geometric_normal[0][l], p.geometric_normal[1][l], p.geometric_normal[2][l]);
        const RayTracer::Segment s = shadow_segment<K>(epsilon, x, ng, light);
        const bool live = rays.valid[l] != 0;
        rays.origin[0][l] = live ? s.origin.x : 0.0f;
        rays.origin[1][l] = live ? s.origin.y : 0.0f;
        rays.origin[2][l] = live ? s.origin.z : 0.0f;
        rays.direction[0][l] = live ? s.direction.x : 0.0f;
        rays.direction[1][l] = live ? s.direction.y : 0.0f;
        rays.direction[2][l] = live ? s.direction.z : 1.0f;
        rays.tfar[l] = live ? s.tfar : -std::numeric_limits<float>::infinity();
    }
    packet.set(rays);
    int active = 0;
    for (int l = 0; l < ShadowPacket::kLanes; ++l) active -= rays.valid[l];
    return active;
}

}  // namespace

int build_shadow_packet(const RayTracer& tracer, const PacketPoints& points, const Vpl& vpl, float clamp2,
                        ShadowPacket& packet, PacketContributions& contribution) {
    return Vpl::with_kind(vpl.kind, [&](auto k) {
        return build_packet_of<decltype(k)::value>(tracer, points, vpl, clamp2, packet, contribution);
    });
}

FullRenderResult render_full(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                             const ShadingOptions& options, bool show_progress, const Ranks& ranks) {
    return render_light_sets(tracer, g, {&vpls}, std::vector<uint32_t>(g.size(), 0), options, show_progress, ranks);
}

FullRenderResult render_light_sets(const RayTracer& tracer, const GatherPoints& g, const LightSets& sets,
                                   const std::vector<uint32_t>& set_of_point, const ShadingOptions& options,
                                   bool show_progress, const Ranks& ranks) {
    const float clamp2 = options.clamp_distance * options.clamp_distance;
    const std::vector<size_t> tiles = ranks.owned(g.tiles());
    std::vector<dvec3> point_sum(g.size(), dvec3(0.0));  // per gather point, in tile order
    std::vector<uint64_t> tile_rays(tiles.size(), 0);
    Progress progress("full render", show_progress ? tiles.size() : 0);
    RenderObserver* const observer = current_observer();

    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t k) {
        const uint32_t begin = g.tile_begin[tiles[k]], end = g.tile_begin[tiles[k] + 1];
        // The tile's points grouped by set, in gather order within each: one set keeps the tile's order.
        std::vector<uint32_t> points(end - begin);
        std::iota(points.begin(), points.end(), begin);
        std::stable_sort(points.begin(), points.end(),
                         [&](uint32_t a, uint32_t b) { return set_of_point[a] < set_of_point[b]; });
        ShadowPacket packet(tracer.packet_width());
        PacketContributions contribution;
        int unoccluded[ShadowPacket::kLanes];
        uint64_t rays = 0;
        for (size_t run = 0; run < points.size();) {
            size_t run_end = run;
            while (run_end < points.size() && set_of_point[points[run_end]] == set_of_point[points[run]]) ++run_end;
            // The run's packets, read by every light of its set, and their sums, lane by lane.
            std::vector<PacketPoints> packets;
            for (size_t p0 = run; p0 < run_end; p0 += ShadowPacket::kLanes)
                packets.emplace_back(g, points.data() + p0,
                                     static_cast<uint32_t>(std::min<size_t>(ShadowPacket::kLanes, run_end - p0)));
            std::vector<std::array<std::array<double, ShadowPacket::kLanes>, 3>> sums(packets.size());
            for (const Vpl& vpl : *sets[set_of_point[points[run]]]) {
                for (size_t q = 0; q < packets.size(); ++q) {
                    const int active = build_shadow_packet(tracer, packets[q], vpl, clamp2, packet, contribution);
                    if (active == 0) continue;
                    rays += active;
                    tracer.occluded(packet);
                    packet.unoccluded(unoccluded);
                    // Every lane adds, a blocked one 0.0, which leaves a sum's bits as they are: no
                    // branch, and two loops (select, then widen and add) that vectorise.
                    float reached[3][ShadowPacket::kLanes];
                    for (int c = 0; c < 3; ++c)
                        for (int l = 0; l < ShadowPacket::kLanes; ++l)
                            reached[c][l] = unoccluded[l] ? contribution.rgb[c][l] : 0.0f;
                    for (int c = 0; c < 3; ++c)
                        for (int l = 0; l < ShadowPacket::kLanes; ++l) sums[q][c][l] += reached[c][l];
                }
            }
            for (size_t q = 0; q < packets.size(); ++q)
                for (uint32_t l = 0; l < packets[q].lanes; ++l)
                    point_sum[points[run + q * ShadowPacket::kLanes + l]] = dvec3(sums[q][0][l], sums[q][1][l], sums[q][2][l]);
            run = run_end;
        }
        tile_rays[k] = rays;
        if (observer) report_gather_tile(*observer, g, tiles[k], point_sum);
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
