// --method random (docs/DESIGN.md section 4.7): the baseline that MRCS's clustering is measured against,
// --columns VPLs drawn in proportion to their flux and scaled to stay unbiased, with MRCS's
// --columns and --mrcs-seed.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& random_method();

}  // namespace mrcs
