// The texel layout of a rasterised hemicube (or full cube), one ray per texel.
#pragma once

#include "mrcs/common.h"

#include <vector>

namespace mrcs {

struct CubeTexel {
    vec3 centre;        // texel centre on the cube surface, local frame (+z = the normal)
    vec3 half_u, half_v;  // half extents of the texel along its face, for jitter
    double raw_form_factor;  // the analytic delta form factor dF of the texel
    float form_factor;       // dF renormalised so the texels sum to exactly 1
    float distance_weight;  // 1/sqrt(1+d^2), d the distance from the face's centre (the report's "seed")
};

// Hemicube of resolution n (even): front face z = 1 with n x n texels, four side faces at x, y = +-1
// with n x n/2 texels over z in [0, 1]; 3n^2 texels, dF = dA / (pi (x^2+y^2+1)^2) on the front and
// z dA / (pi (u^2+z^2+1)^2) on a side.
std::vector<CubeTexel> make_hemicube(int n);
// Full cube for isotropic lights: six n x n faces, dF = dA / (4 pi (u^2+v^2+1)^(3/2)); 6n^2 texels.
std::vector<CubeTexel> make_cube(int n);
// Sum of the analytic delta form factors before renormalisation (tends to 1 as n grows).
double raw_form_factor_sum(const std::vector<CubeTexel>& texels);

}  // namespace mrcs
