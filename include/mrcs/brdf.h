// The glTF 2.0 metallic-roughness BRDF (the specification's Appendix B), evaluated, sampled and
// integrated at one surface point (docs/DESIGN.md, "Materials").
#pragma once

#include "mrcs/common.h"

#include <optional>

namespace mrcs {

enum class MaterialModel { Gltf, Lambert };  // --materials gltf|lambert

// glTF 2.0 metallic-roughness BRDF at one surface point, textures and factors applied.
struct Brdf {
    Color base_color{0.8f};
    float metallic = 0.0f;
    float roughness = 1.0f;   // perceptual; alpha = roughness^2
    bool lambert = false;     // --materials lambert: f = base_color / pi and nothing else

    // f(wo, wi) in 1/sr, without the cosine, for unit wo (towards the viewer) and wi (towards the
    // light) about the unit shading normal n; zero unless both lie above n's horizon.
    Color eval(const vec3& n, const vec3& wo, const vec3& wi) const;
    bool is_lambertian() const { return lambert; }

    struct Sample { vec3 wi; Color weight; float pdf; };  // weight = f cos / pdf
    // A direction wi drawn from pdf(n, wo, .): the specular lobe by GGX visible normals (Heitz 2018),
    // the diffuse one by the cosine, the lobe chosen by u_lobe in proportion to their estimated
    // weights. None where the drawn direction falls below the horizon (or wo does).
    std::optional<Sample> sample(const vec3& n, const vec3& wo, vec2 u, float u_lobe) const;
    // The solid-angle density of sample()'s directions at wi.
    float pdf(const vec3& n, const vec3& wo, const vec3& wi) const;
    // Directional albedo: the integral of f cos over wi, for wo (tabulated or closed form; accurate to 1e-3).
    Color albedo(const vec3& n, const vec3& wo) const;

    // GGX alpha = roughness^2, kept off 0, where the distribution is a delta (the specification's note).
    float alpha() const;
    // The probability that sample() draws the specular lobe, for cos(n, wo) = cos_o.
    float specular_probability(float cos_o) const;

    static constexpr float kMinAlpha = 1e-3f;
};

// The factors of the lambert model for a surface of albedo rho: what mrcs rendered before glTF materials.
inline Brdf lambertian_brdf(const Color& albedo) {
    Brdf b;
    b.base_color = albedo;
    b.lambert = true;
    return b;
}

// The pieces of the specular microfacet lobe, exposed for tests and bounds (Lightcuts').
namespace ggx {
// Trowbridge-Reitz D(h) for cos(n, h) = cos_h and sin^2(n, h) = sin2_h (passed apart: no cancellation near the peak).
float distribution(float alpha, float cos_h, float sin2_h);
// Height-correlated Smith visibility V = G2 / (4 |n.l| |n.v|), the specification's nu.
float visibility(float alpha, float cos_o, float cos_i);
// Smith masking G1 of one direction.
float masking(float alpha, float cos_v);
// Schlick's weight (1 - |v.h|)^5.
float schlick_weight(float cos_vh);
}  // namespace ggx

}  // namespace mrcs
