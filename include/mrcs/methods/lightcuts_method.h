// --method lightcuts (docs/DESIGN.md section 13): per gather point, a cut through light trees over the
// same VPLs as the full render, refined until each node's error bound is under --lightcuts-error
// of the cut's estimate.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& lightcuts_method();

}  // namespace mrcs
