// --method mrcs (docs/DESIGN.md section 4): Matrix Row-Column Sampling, with --seeds K estimates on the
// same VPLs measured against the full render.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& mrcs_method();

// The flags the random baseline takes from MRCS: the column budget and the seed of its own choices.
const MethodFlag& columns_flag();
const MethodFlag& mrcs_seed_flag();
// --mrcs-seed, else --seed.
uint64_t mrcs_seed(const RenderSettings& settings);

}  // namespace mrcs
