// The exact sum of every VPL's direct light at every gather point: A.1, the ground truth.
#pragma once

#include "mrcs/gather.h"
#include "mrcs/ranks.h"
#include "mrcs/vpl.h"

#include <vector>

namespace mrcs {

struct ShadingOptions {
    float clamp_distance = 0.0f;  // absolute: d^2 is replaced by max(d^2, clamp_distance^2); 0 = off
};

// The BRDFs of N gather points where they are evaluated per light, by lane: null on a Lambertian
// lane (its weight holds albedo / pi), else the BRDF and the direction towards the camera.
template <int N>
struct GlossyLanes {
    const Brdf* brdf[N];
    float outgoing[3][N];
};

// Entry A_ij without visibility for N gather points at once, [component][lane] (structure of
// arrays), and one VPL of kind K: the light it sends to each (zero when facing away). A sun's is
// weight . E . max(0, n_x . -w): no distance, no clamping. With `glossy`, each glossy lane's weight
// is first multiplied by its f(w_o, w_i), w_i towards the light; Lambertian lanes keep theirs, so
// a Lambertian packet gives the same bits with or without it. Each step is a loop over the lanes
// with no branch, which the compiler vectorises (the packet set-up runs sixteen lanes), but for
// the BRDF's evaluation; the scalar function below is the case of one lane, so every caller gets
// the same bits.
template <Vpl::Kind K, int N>
void unshadowed_contributions(const Vpl& vpl, const float (&x)[3][N], const float (&n)[3][N],
                              const float (&weight)[3][N], float clamp2, float (&out)[3][N],
                              const GlossyLanes<N>* glossy = nullptr) {
    const Vpl light = vpl;  // a local copy: no store to `out` can change it, so no lane reloads it
    // weight . f on the glossy lanes that the light reaches (lit), towards(l) the unit direction to it.
    float reflected[3][N];
    auto reflect = [&](const int* lit, auto towards) {
        for (int l = 0; l < N; ++l) {
            Color f(1.0f);
            if (const Brdf* brdf = glossy->brdf[l])
                f = lit[l] ? brdf->eval(vec3(n[0][l], n[1][l], n[2][l]),
                                        vec3(glossy->outgoing[0][l], glossy->outgoing[1][l], glossy->outgoing[2][l]),
                                        towards(l))
                           : Color(0.0f);
            for (int c = 0; c < 3; ++c) reflected[c][l] = glossy->brdf[l] ? weight[c][l] * f[c] : weight[c][l];
        }
    };
    if constexpr (K == Vpl::Kind::Directional) {
        float cosine[N];
        int lit[N];
        for (int l = 0; l < N; ++l) {
            const vec3 n_x(n[0][l], n[1][l], n[2][l]);
            cosine[l] = glm::max(0.0f, -glm::dot(n_x, light.normal));
            lit[l] = cosine[l] > 0.0f;
        }
        if (glossy) reflect(lit, [&](int) { return -light.normal; });
        auto shade = [&](const float (&wt)[3][N]) {
            for (int l = 0; l < N; ++l) {
                out[0][l] = wt[0][l] * light.flux.r * cosine[l];
                out[1][l] = wt[1][l] * light.flux.g * cosine[l];
                out[2][l] = wt[2][l] * light.flux.b * cosine[l];
            }
        };
        glossy ? shade(reflected) : shade(weight);
    } else {
        float w[3][N], d2[N], scale[N], inv_d[N];
        int lit[N];  // not bool: lanes as wide as the floats they select, for the vectoriser
        for (int l = 0; l < N; ++l) {
            const vec3 wl = vec3(x[0][l], x[1][l], x[2][l]) - light.position;
            w[0][l] = wl.x;
            w[1][l] = wl.y;
            w[2][l] = wl.z;
            d2[l] = glm::dot(wl, wl);
            // The facing test needs no normalising; one reciprocal then serves the direction and
            // the cosine.
            const float facing = -glm::dot(vec3(n[0][l], n[1][l], n[2][l]), wl);
            lit[l] = (facing > 0.0f) & (d2[l] > 0.0f);  // & not &&: no branch
            inv_d[l] = 1.0f / std::sqrt(lit[l] ? d2[l] : 1.0f);
            scale[l] = facing * inv_d[l] / glm::max(d2[l], clamp2);
        }
        // Whole packets face away from most lights in some views (the atrium's: 5 pairs in 6).
        int any_lit = 0;
        for (int l = 0; l < N; ++l) any_lit |= lit[l];
        if (!any_lit) {
            for (int c = 0; c < 3; ++c)
                for (int l = 0; l < N; ++l) out[c][l] = 0.0f;
            return;
        }
        if (glossy) reflect(lit, [&](int l) { return -vec3(w[0][l], w[1][l], w[2][l]) * inv_d[l]; });
        auto shade = [&](const float (&wt)[3][N]) {
            for (int l = 0; l < N; ++l) {
                const Color intensity = light.intensity<K>(vec3(w[0][l], w[1][l], w[2][l]) * inv_d[l]);
                const float r = wt[0][l] * intensity.r * scale[l], g = wt[1][l] * intensity.g * scale[l],
                            b = wt[2][l] * intensity.b * scale[l];
                out[0][l] = lit[l] ? r : 0.0f;
                out[1][l] = lit[l] ? g : 0.0f;
                out[2][l] = lit[l] ? b : 0.0f;
            }
        };
        glossy ? shade(reflected) : shade(weight);
    }
}

// One lane: brdf null for a Lambertian point (its weight holds albedo / pi), else its BRDF and
// unit outgoing direction.
inline Color unshadowed_contribution(const Vpl& vpl, const vec3& x, const vec3& n_x, const Color& weight, float clamp2,
                                     const Brdf* brdf = nullptr, const vec3& outgoing = vec3(0.0f)) {
    const float xs[3][1] = {{x.x}, {x.y}, {x.z}}, ns[3][1] = {{n_x.x}, {n_x.y}, {n_x.z}},
                ws[3][1] = {{weight.r}, {weight.g}, {weight.b}};
    const GlossyLanes<1> lane{{brdf}, {{outgoing.x}, {outgoing.y}, {outgoing.z}}};
    float out[3][1];
    Vpl::with_kind(vpl.kind, [&](auto k) {
        unshadowed_contributions<decltype(k)::value>(vpl, xs, ns, ws, clamp2, out, brdf ? &lane : nullptr);
    });
    return Color(out[0][0], out[1][0], out[2][0]);
}

// The same at gather point i.
inline Color unshadowed_contribution(const Vpl& vpl, const GatherPoints& g, size_t i, float clamp2) {
    return unshadowed_contribution(vpl, g.position[i], g.shading_normal[i], g.weight[i], clamp2, g.glossy(i),
                                   g.outgoing[i]);
}

// The shadow ray from gather point x (geometric normal ng) to a VPL of kind K: up to its position,
// or for a sun towards it to infinity; epsilon is the tracer's.
template <Vpl::Kind K>
inline RayTracer::Segment shadow_segment(float epsilon, const vec3& x, const vec3& ng, const Vpl& vpl) {
    if constexpr (K == Vpl::Kind::Directional) {
        const vec3 towards = -vpl.normal;
        return {RayTracer::offset_origin(x, ng, towards, epsilon), towards, std::numeric_limits<float>::infinity()};
    } else {
        return RayTracer::segment_to(x, ng, vpl.position, epsilon);
    }
}

inline RayTracer::Segment shadow_segment(const RayTracer& tracer, const vec3& x, const vec3& ng, const Vpl& vpl) {
    return Vpl::with_kind(vpl.kind, [&](auto k) { return shadow_segment<decltype(k)::value>(tracer.epsilon(), x, ng, vpl); });
}

// The gather points of one packet, a lane each, as structure of arrays: what the packet set-up
// reads, sixteen lanes at a time. Lanes from `lanes` on hold zeros and are never traced.
struct PacketPoints {
    static constexpr int kLanes = ShadowPacket::kLanes;
    alignas(64) float position[3][kLanes], shading_normal[3][kLanes], geometric_normal[3][kLanes],
        weight[3][kLanes];
    uint32_t lanes;
    GlossyLanes<kLanes> glossy_lanes;  // read only where `glossy`
    bool glossy;  // whether a lane is glossy: else the packet set-up evaluates no BRDF

    PacketPoints(const GatherPoints& gather, const uint32_t* points, uint32_t lanes);
};

// A packet's unshadowed entries, lane by lane: r, g, b.
struct PacketContributions {
    alignas(64) float rgb[3][ShadowPacket::kLanes];
};

// Fills `packet` with the shadow rays of `points` towards one VPL and `contribution` with their
// unshadowed entries; lanes with nothing to trace hold dead rays (and when no lane has anything,
// every lane is only made inactive). Returns the number of active lanes. The renderer and the
// benchmark build packets with it.
int build_shadow_packet(const RayTracer& tracer, const PacketPoints& points, const Vpl& vpl, float clamp2,
                        ShadowPacket& packet, PacketContributions& contribution);

struct FullRenderResult {
    std::vector<dvec3> radiance;  // per pixel, VPL light only (add GatherPoints::emission for the image)
    uint64_t shadow_rays = 0;     // rays actually traced (lanes whose unshadowed contribution is > 0)
};

// Every gather point against every VPL, tiles in parallel, VPLs in order: the result is the same
// for any thread count and any number of ranks. The ranks split the tiles; the radiance is
// complete on the root only, the ray count on every rank.
FullRenderResult render_full(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                             const ShadingOptions& options, bool show_progress = true,
                             const Ranks& ranks = Ranks::self());

// Each gather point i shaded by the lights of its set, *sets[set_of_point[i]], in their order
// (LightSlice: a set per slice, its representatives); render_full is the case of one set. A tile's
// points of one set make the packets. The same for any thread count and any number of ranks (they
// split the tiles); the radiance is complete on the root only, the ray count on every rank.
FullRenderResult render_light_sets(const RayTracer& tracer, const GatherPoints& gather,
                                   const LightSets& sets, const std::vector<uint32_t>& set_of_point,
                                   const ShadingOptions& options, bool show_progress = true,
                                   const Ranks& ranks = Ranks::self());

// Each pixel's sum of its gather points' values, added in gather point order (so that the image
// does not depend on how the points were shared out).
std::vector<dvec3> sum_per_pixel(const GatherPoints& gather, const std::vector<dvec3>& point_values);

}  // namespace mrcs
