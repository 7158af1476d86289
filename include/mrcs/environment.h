// The sky (docs/DESIGN.md section 8): a lat-long radiance map or a constant, seen by rays that miss the
// scene, and its importance sampling into sky suns.
#pragma once

#include "mrcs/image.h"
#include "mrcs/scene.h"

#include <string>
#include <vector>

namespace mrcs {

// Mitsuba 3's lat-long convention, +Y up: u = atan2(d.x, -d.z) / 2pi wrapped to [0, 1),
// v = acos(d.y) / pi (v = 0 straight up), for a unit direction d pointing away from the scene.
vec2 latlong_uv(const vec3& d);
// The unit direction at (u, v), the inverse of latlong_uv.
vec3 latlong_direction(float u, float v);

class Environment {
public:
    // A constant sky of radiance L.
    static Environment constant(const Color& radiance);
    // A lat-long map (row 0 straight up) scaled by `scale`.
    static Environment from_map(Image map, float scale);
    // Reads an EXR or HDR lat-long map through OpenImageIO.
    static Environment from_file(const std::string& path, float scale);

    // Radiance arriving from direction d (unit, pointing away from the scene): bilinear between
    // pixel centres (at half-integers), wrapping in u, clamped in v.
    Color radiance(const vec3& d) const;

    struct Sample {
        vec3 direction;  // unit, pointing away from the scene
        float pdf;       // per solid angle
    };
    // A direction drawn in proportion to luminance x solid angle, piecewise constant over the
    // map's pixels (uniform over the sphere for a constant sky), from (u1, u2) in [0,1)^2.
    Sample sample(double u1, float u2) const;
    float pdf(const vec3& d) const;

private:
    Environment() = default;
    void build_distribution();
    Color texel(int x, int y) const { return map_.pixels[static_cast<size_t>(y) * map_.width + x]; }

    Image map_;                        // 1 x 1 for a constant sky
    std::vector<double> cdf_;          // over pixels, row-major, of the sampling weights
    std::vector<float> pixel_pdf_;     // per pixel: probability / solid angle of the pixel
};

// M sky suns: directions from a Latin hypercube of M strata of the sampling distribution (keyed
// by seed), each of
// irradiance E = L(w) / (M pdf(w)), an unbiased estimate of the sky's direct light.
std::vector<DirectionalLight> sample_sky_suns(const Environment& sky, int count, uint64_t seed);

}  // namespace mrcs
