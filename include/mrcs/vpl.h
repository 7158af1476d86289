// Virtual point lights: the scene's lights (level 0) and the bounces shot from them through
// ray-grid hemicubes (levels 1..L), or, from a sun, through an orthographic ray grid.
#pragma once

#include "mrcs/brdf.h"
#include "mrcs/environment.h"
#include "mrcs/ray_tracer.h"

#include <type_traits>
#include <vector>

namespace mrcs {

struct Vpl {
    // Directional: a sun (glTF's or a sky sun), parallel light from infinitely far away. Glossy: a
    // bounce off a non-Lambertian surface, emitting with its BRDF for the light's incident direction.
    enum class Kind : uint8_t { Cosine, Point, Spot, Directional, Glossy };
    // f(std::integral_constant<Kind, kind>{}): code written once per kind, chosen at run time.
    template <class F>
    static decltype(auto) with_kind(Kind kind, F&& f) {
        switch (kind) {
        case Kind::Point: return f(std::integral_constant<Kind, Kind::Point>{});
        case Kind::Spot: return f(std::integral_constant<Kind, Kind::Spot>{});
        case Kind::Directional: return f(std::integral_constant<Kind, Kind::Directional>{});
        case Kind::Glossy: return f(std::integral_constant<Kind, Kind::Glossy>{});
        case Kind::Cosine: break;
        }
        return f(std::integral_constant<Kind, Kind::Cosine>{});
    }
    vec3 position{0.0f};            // directional: unused
    vec3 normal{0.0f, 0.0f, 1.0f};  // cosine and glossy: the surface's shading normal; spot: the axis;
                                    // directional: the unit direction the light travels
    Color flux{0.0f};               // cosine: total flux; point and spot: 4 pi x peak intensity;
                                    // directional: irradiance E (W/m^2); glossy: the flux that
                                    // arrived (before the surface's reflectance)
    vec3 incident{0.0f, 0.0f, 1.0f};  // glossy: unit direction towards where its light came from
    Brdf brdf;                        // glossy: its surface's BRDF
    float cos_outer = -1.0f, cos_inner = -1.0f;  // spot cone
    Kind kind = Kind::Cosine;
    uint8_t level = 0;
    uint32_t triangle = kNoTriangle;  // the surface it lies on (level-0 area samples: the emitter)
    static constexpr uint32_t kNoTriangle = ~0u;

    // Radiant intensity I(w) towards unit direction w (W/sr), of a VPL with a position.
    Color intensity(const vec3& w) const {
        return with_kind(kind, [&](auto k) { return intensity<decltype(k)::value>(w); });
    }
    // The same for a VPL known to be of kind K, with no branch (the packet set-up runs it over lanes).
    template <Kind K>
    Color intensity(const vec3& w) const {
        if constexpr (K == Kind::Cosine) return flux * (glm::max(0.0f, glm::dot(normal, w)) * kInvPi);
        else if constexpr (K == Kind::Point) return flux * (0.25f * kInvPi);
        else if constexpr (K == Kind::Spot) return flux * (0.25f * kInvPi * spot_falloff(w));
        else if constexpr (K == Kind::Glossy)
            return flux * brdf.eval(normal, w, incident) * glm::max(0.0f, glm::dot(normal, w));
        else return Color(0.0f);  // a sun has no position and no intensity: its light is irradiance
    }
    // glTF's smooth spot falloff in [0, 1].
    float spot_falloff(const vec3& w) const {
        const float scale = 1.0f / glm::max(0.001f, cos_inner - cos_outer);
        const float a = glm::clamp((glm::dot(normal, w) - cos_outer) * scale, 0.0f, 1.0f);
        return a * a;
    }
};

// Point and spot lights emit over the whole sphere (a full cube shoots their bounces).
inline bool is_isotropic(Vpl::Kind kind) { return kind == Vpl::Kind::Point || kind == Vpl::Kind::Spot; }

enum class VplWeights { FormFactor, Seed };
enum class VplSampling { Hemicube, Random };
// How a bounce off a non-Lambertian surface emits: Brdf with its BRDF for its incident direction
// (the full render then converges to the path tracer), Diffuse as a cosine VPL of that surface's
// directional albedo for it (Hasan 2007). A Lambertian surface's VPL is the same cosine VPL in both.
enum class VplEmission { Brdf, Diffuse };

struct VplOptions {
    int levels = 1;                  // deepest level kept (0 = the lights alone)
    int area_samples = 64;           // level-0 VPLs per area light
    std::vector<int> hemicube{8};    // resolution per level; the last one repeats
    bool jitter = false;             // jitter each ray inside its texel
    VplWeights weights = VplWeights::FormFactor;
    VplSampling sampling = VplSampling::Hemicube;
    VplEmission emission = VplEmission::Brdf;
    int sun_grid = 64;     // G x G orthographic rays shoot a glTF sun's level 1 (jittered with `jitter`)
    int env_lights = 1024; // sky suns the sky becomes
    int env_grid = 4;      // G x G orthographic rays per sky sun, always jittered
    uint64_t seed = 1;

    int resolution_for_source_level(int level) const {
        return hemicube[std::min<size_t>(static_cast<size_t>(level), hemicube.size() - 1)];
    }
};

struct VplSet {
    std::vector<Vpl> vpls;
    std::vector<size_t> per_level;  // count of VPLs at each level 0..levels
    uint64_t rays = 0;              // rays shot to place them
};

// Level 0: the area lights' samples, the punctual lights, the glTF suns, then the sky's suns
// (when there is a sky). Deterministic for a given seed, whatever the thread count.
VplSet generate_vpls(const RayTracer& tracer, const VplOptions& options, const Environment* sky = nullptr);

// The level-0 VPL of a punctual light.
Vpl punctual_vpl(const PunctualLight& light);
// The level-0 VPL of a sun.
Vpl directional_vpl(const DirectionalLight& light);

// Half the diagonal of the scene's bounding box: the radius of the sphere around it that sun
// grids cover.
float scene_radius(const Scene& scene);
// All a VPL emits (W), for choosing among VPLs in proportion to it: its flux, for a glossy one its
// flux times its directional albedo, for a sun its irradiance over the scene's cross-section pi R^2.
Color emitted_power(const Vpl& vpl, float scene_radius);

// Sets of lights by reference: LightSlice's set per slice, or every other method's one set (the
// VPL set itself or its representatives), never copied.
using LightSets = std::vector<const std::vector<Vpl>*>;
inline LightSets light_sets(const std::vector<std::vector<Vpl>>& sets) {
    LightSets refs;
    for (const auto& set : sets) refs.push_back(&set);
    return refs;
}

}  // namespace mrcs
