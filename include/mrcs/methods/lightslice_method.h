// --method lightslice (docs/DESIGN.md section 14): MRCS's clustering made on one row per slice of
// nearby gather points and refined per slice on the rows of its nearest slices.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& lightslice_method();

}  // namespace mrcs
