// Warping of uniform samples to the distributions mrcs samples from.
#pragma once

#include "mrcs/common.h"

namespace mrcs {

// An orthonormal frame around a unit normal (Duff et al. 2017, branchless).
struct Frame {
    vec3 t, b, n;
    explicit Frame(const vec3& normal) : n(normal) {
        float sign = std::copysign(1.0f, n.z);
        float a = -1.0f / (sign + n.z);
        float bb = n.x * n.y * a;
        t = vec3(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x);
        b = vec3(bb, sign + n.y * n.y * a, -n.y);
    }
    vec3 to_world(const vec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

// Cosine-weighted direction on the hemisphere around +z (pdf cos/pi).
inline vec3 sample_cosine_hemisphere(float u1, float u2) {
    float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
    return vec3(r * std::cos(phi), r * std::sin(phi), std::sqrt(glm::max(0.0f, 1.0f - u1)));
}

// Uniform direction on the unit sphere (pdf 1/4pi).
inline vec3 sample_uniform_sphere(float u1, float u2) {
    float z = 1.0f - 2.0f * u1, r = std::sqrt(glm::max(0.0f, 1.0f - z * z)), phi = 2.0f * kPi * u2;
    return vec3(r * std::cos(phi), r * std::sin(phi), z);
}

// Uniform barycentrics (b1, b2) on a triangle; the point is (1-b1-b2) p0 + b1 p1 + b2 p2.
inline vec2 sample_triangle(float u1, float u2) {
    float s = std::sqrt(u1);
    return vec2(s * (1.0f - u2), s * u2);
}

}  // namespace mrcs
