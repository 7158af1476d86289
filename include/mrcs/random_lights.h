// The baseline that MRCS's clustering is measured against (docs/DESIGN.md section 4.7): c VPLs drawn
// with replacement in proportion to the luminance of their flux (a sun's: its irradiance over the
// scene's cross-section, see emitted_power), each scaled by 1/(c p_j). No rows,
// no clustering: the same column cost as MRCS, and unbiased.
#pragma once

#include "mrcs/vpl.h"

#include <vector>

namespace mrcs {

// The drawn VPLs in VPL order, one per distinct VPL drawn, its flux scaled by t/(c p_j) for a VPL
// drawn t times; deterministic for a given seed.
std::vector<Vpl> sample_random_vpls(const std::vector<Vpl>& vpls, int count, uint64_t seed, float scene_radius);

}  // namespace mrcs
