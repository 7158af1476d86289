// Basic types shared by every part of mrcs.
#pragma once

#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace mrcs {

using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using dvec3 = glm::dvec3;
using mat4 = glm::mat4;
using Color = glm::vec3;  // linear RGB radiance, flux or albedo

// Every user-facing failure: the message is one line naming what is wrong.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A failure that is the caller's wording (an unknown flag, a bad value, a flag or an output a run
// cannot take): the command line exits 2 for it, 1 for any other Error.
class UsageError : public Error {
public:
    using Error::Error;
};

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 1.0f / kPi;

inline float max_component(const Color& c) { return glm::max(c.r, glm::max(c.g, c.b)); }
inline bool is_black(const Color& c) { return (c.r <= 0.0f) & (c.g <= 0.0f) & (c.b <= 0.0f); }
// Rec. 709 luminance: what choices "in proportion to a light's power" weigh colours by.
inline double luminance(const Color& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

struct Bounds {
    vec3 lower{std::numeric_limits<float>::max()};
    vec3 upper{-std::numeric_limits<float>::max()};
    void extend(const vec3& p) { lower = glm::min(lower, p); upper = glm::max(upper, p); }
    float diagonal() const { return upper.x >= lower.x ? glm::length(upper - lower) : 0.0f; }
};

}  // namespace mrcs
