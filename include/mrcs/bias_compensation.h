// Bias compensation for the clamp (Kollig and Keller 2004, docs/DESIGN.md section 3): the share of each
// VPL's light that --clamp-distance removes near surfaces is added back by an unbiased estimate,
// so that clamped VPL light plus compensation converges to the unclamped transport at --levels.
#pragma once

#include "mrcs/gather.h"
#include "mrcs/ranks.h"
#include "mrcs/vpl.h"

#include <vector>

namespace mrcs {

struct CompensationOptions {
    float clamp_distance = 0.0f;  // r, absolute, as the render clamped with; 0: nothing to add back
    int levels = 1;               // the deepest VPL level of the set the lights come from (--levels)
    uint64_t seed = 1;
};

// For gather points [begin, end) (a tile), out[i - begin] = what the clamp removed from the light
// of `lights` at gather point i, in the units of render_full's per-gather-point sums (its weight,
// albedo / (pi n), n its pixel's samples, applied): add it to its pixel as render_full adds those.
// `lights` are the VPLs the image was rendered with (every VPL, or MRCS's or random's scaled ones).
// Each gather point's randomness is keyed by (seed, its index, depth), so the values do not depend
// on how the gather points are split into tiles or threads. Returns the rays traced (gather and shadow rays).
uint64_t compensate_tile(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather, uint32_t begin,
                         uint32_t end, const std::vector<Vpl>& lights, const CompensationOptions& options, dvec3* out);

struct CompensationResult {
    std::vector<dvec3> value;  // per gather point
    uint64_t rays = 0;
};

// compensate_tile over every tile of the gather points, tiles in parallel.
// The ranks split the tiles; the values are complete on the root only, the ray count on every rank.
CompensationResult compensate_bias(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather,
                                   const std::vector<Vpl>& lights, const CompensationOptions& options,
                                   bool show_progress = true, const Ranks& ranks = Ranks::self());
// The same with each gather point i compensated for the lights of its set, *sets[set_of_point[i]]
// (LightSlice's slices; render_light_sets in full_renderer.h).
CompensationResult compensate_bias(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather,
                                   const LightSets& sets, const std::vector<uint32_t>& set_of_point,
                                   const CompensationOptions& options, bool show_progress = true,
                                   const Ranks& ranks = Ranks::self());

}  // namespace mrcs
