// --method path: the unbiased diffuse path tracer (path_tracer.h), an independent reference that
// renders from camera rays alone.
#pragma once

#include "mrcs/method.h"

namespace mrcs {

const MethodEntry& path_method();

}  // namespace mrcs
