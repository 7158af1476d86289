// --method full (docs/DESIGN.md section 3): every gather point against every VPL, exactly: A.1, the
// ground truth.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& full_method();

}  // namespace mrcs
