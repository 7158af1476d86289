// The exact sum of every VPL's direct light at every gather point: A.1, the ground truth.
#pragma once

#include "mrcs/gather.h"
#include "mrcs/ranks.h"
#include "mrcs/vpl.h"

#include <vector>

namespace mrcs {

struct ShadingOptions {
    float clamp_distance = 0.0f;  // absolute: d^2 is replaced by max(d^2, clamp_distance^2); 0 = off
};

// Entry A_ij without visibility: the light VPL j sends to gather point i (zero when facing away).
// A sun's is weight . E . max(0, n_x . -w): no distance, no clamping.
inline Color unshadowed_contribution(const Vpl& vpl, const vec3& x, const vec3& n_x, const Color& weight, float clamp2) {
    if (vpl.kind == Vpl::Kind::Directional) return weight * vpl.flux * glm::max(0.0f, -glm::dot(n_x, vpl.normal));
    const vec3 w = x - vpl.position;
    const float d2 = glm::dot(w, w);
    // The facing test needs no normalising; one reciprocal then serves the direction and the cosine
    // (the division per component was most of a packet's set-up).
    const float facing = -glm::dot(n_x, w);
    if (!(facing > 0.0f) || !(d2 > 0.0f)) return Color(0.0f);
    const float inv_d = 1.0f / std::sqrt(d2);
    return weight * vpl.intensity(w * inv_d) * (facing * inv_d / glm::max(d2, clamp2));
}

// The shadow ray from gather point x (geometric normal ng) to a VPL: up to its position, or for a
// sun towards it to infinity.
inline RayTracer::Segment shadow_segment(const RayTracer& tracer, const vec3& x, const vec3& ng, const Vpl& vpl) {
    if (vpl.kind == Vpl::Kind::Directional) {
        const vec3 towards = -vpl.normal;
        return {tracer.offset_origin(x, ng, towards), towards, std::numeric_limits<float>::infinity()};
    }
    return tracer.segment_to(x, ng, vpl.position);
}

// Fills `packet` with the shadow rays of gather points points[0..lanes) towards one VPL and
// `contribution` with their unshadowed entries; lanes with nothing to trace hold dead rays.
// Returns the number of active lanes. The renderer and the benchmark build packets with it.
int build_shadow_packet(const RayTracer& tracer, const GatherPoints& gather, const uint32_t* points, uint32_t lanes,
                        const Vpl& vpl, float clamp2, ShadowPacket& packet, Color contribution[ShadowPacket::kLanes]);

struct FullRenderResult {
    std::vector<dvec3> radiance;  // per pixel, VPL light only (add GatherPoints::emission for the image)
    uint64_t shadow_rays = 0;     // rays actually traced (lanes whose unshadowed contribution is > 0)
};

// Every gather point against every VPL, tiles in parallel, VPLs in order: the result is the same
// for any thread count and any number of ranks. The ranks split the tiles; the radiance is
// complete on the root only, the ray count on every rank.
FullRenderResult render_full(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                             const ShadingOptions& options, bool show_progress = true,
                             const Ranks& ranks = Ranks::self());

// Each gather point i shaded by the lights of its set, *sets[set_of_point[i]], in their order
// (LightSlice: a set per slice, its representatives); render_full is the case of one set. A tile's
// points of one set make the packets. The same for any thread count and any number of ranks (they
// split the tiles); the radiance is complete on the root only, the ray count on every rank.
FullRenderResult render_light_sets(const RayTracer& tracer, const GatherPoints& gather,
                                   const LightSets& sets, const std::vector<uint32_t>& set_of_point,
                                   const ShadingOptions& options, bool show_progress = true,
                                   const Ranks& ranks = Ranks::self());

// Each pixel's sum of its gather points' values, added in gather point order (so that the image
// does not depend on how the points were shared out).
std::vector<dvec3> sum_per_pixel(const GatherPoints& gather, const std::vector<dvec3>& point_values);

}  // namespace mrcs
