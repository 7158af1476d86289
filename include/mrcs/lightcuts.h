// Lightcuts (Walter et al. 2005; docs/DESIGN.md section 13): per gather point, a cut through binary
// trees of the VPLs, each node of the cut shaded by one representative VPL carrying the whole
// node's intensity, refined where the node's error bound is large against the cut's estimate.
#pragma once

#include "mrcs/gather.h"
#include "mrcs/ranks.h"
#include "mrcs/vpl.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace mrcs {

struct LightcutsOptions {
    float error = 0.02f;          // epsilon: refine while the largest bound > epsilon x the cut's estimate
    int max_cut = 1000;           // nodes in a cut at most
    uint64_t seed = 1;            // keys the representatives
    float clamp_distance = 0.0f;  // absolute, as in ShadingOptions
};

// One binary tree over the VPLs of one kind; nodes[0] is the root, leaves hold one VPL each.
struct LightTree {
    // Oriented: cosine and glossy VPLs. Omni: point and spot VPLs (spots bound as points). Directional: suns.
    enum class Kind : uint8_t { Oriented, Omni, Directional };
    static constexpr uint32_t kNone = ~0u;

    struct Node {
        Bounds box;                  // its lights' positions (not for suns)
        vec3 cone_axis{0, 0, 1};     // oriented: bounds the normals; directional: the directions of travel
        float cone_angle = 0.0f;     // the cone's half-angle in radians (0 for omni)
        Color flux{0.0f};            // sum of its lights' Vpl::flux (suns: irradiance)
        // Its lights' intensity per unit of flux is at most diffuse_peak x cos(emission) +
        // specular_peak (emission_bound); cosine VPLs: 1/pi and 0.
        float diffuse_peak = 0.0f, specular_peak = 0.0f;
        uint32_t representative = kNone;  // a VPL index: the light that shades the node
        uint32_t first_vpl = kNone;  // its smallest VPL index: orders a cut's sum
        uint32_t left = kNone, right = kNone;  // children (kNone for a leaf)
        bool leaf() const { return left == kNone; }
    };

    Kind kind = Kind::Oriented;
    std::vector<Node> nodes;  // empty when there is no light of its kind
};

// The three trees over a VPL list, in LightTree::Kind order.
using LightTrees = std::array<LightTree, 3>;

// Built top-down by the paper's similarity metric; representatives keyed by seed. Deterministic.
LightTrees build_light_trees(const std::vector<Vpl>& vpls, float scene_diagonal, uint64_t seed);

// Node intensity per unit of Vpl::flux: Cosine 1/pi (the peak of flux cos/pi), Point and Spot
// 1/(4 pi), Directional 1 (the flux is the irradiance).
float intensity_per_flux(LightTree::Kind kind);

// A VPL's intensity over its flux, I(w) / flux, is at most diffuse x max(0, cos(n, w)) + specular
// (0 where cos <= 0): cosine VPLs 1/pi and 0, omni 1/(4 pi) and 0, glossy ones the peaks of their
// BRDF's lobes for their incident direction (the diffuse lobe's albedo / pi; the GGX lobe's largest
// D V cos times the largest Fresnel).
struct EmissionBound {
    float diffuse, specular;
};
EmissionBound emission_bound(const Vpl& vpl);

// The node's upper bound I_C . M_ub . G_ub on the sum of its lights' unshadowed contributions at
// gather point x (shading normal n_x, weight as GatherPoints'), clamp2 the squared clamp radius.
// A Lambertian point (brdf null): M_ub = albedo / pi (in the weight) x the largest cosine into the
// node's box; a glossy one: the largest f(outgoing, w) cos over the directions w into the box (or the
// sun tree's cone), the GGX lobe bounded conservatively, so that error 0 stays exact.
Color node_bound(const LightTree& tree, const LightTree::Node& node, const vec3& x, const vec3& n_x,
                 const Color& weight, float clamp2, const Brdf* brdf = nullptr, const vec3& outgoing = vec3(0.0f));

// The node's estimate without visibility: its representative's unshadowed contribution with the
// node's total flux. For a leaf, exactly its VPL's unshadowed_contribution.
Color node_unshadowed_estimate(const LightTree::Node& node, const std::vector<Vpl>& vpls, const vec3& x,
                               const vec3& n_x, const Color& weight, float clamp2, const Brdf* brdf = nullptr,
                               const vec3& outgoing = vec3(0.0f));

struct LightcutsResult {
    std::vector<dvec3> radiance;     // per pixel, VPL light only (root rank only)
    std::vector<uint32_t> cut_size;  // per gather point (root rank only)
    uint64_t shadow_rays = 0;
    std::array<size_t, 3> nodes_per_tree{};  // LightTree::Kind order
    double build_seconds = 0.0;
};

// Each gather point's lightcut, tiles split among threads and ranks as in render_full: the same
// output for any thread count and any number of ranks. With error 0 and max_cut >= the number of
// VPLs it equals render_full exactly.
LightcutsResult render_lightcuts(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                                 const LightcutsOptions& options, float scene_diagonal, bool show_progress,
                                 const Ranks& ranks = Ranks::self());

// The report's `lightcuts` block: cut size {mean, max, deciles}, nodes per tree, build seconds.
nlohmann::json lightcuts_report(const LightcutsResult& result);

// PNG of the cut size per pixel (mean over its gather points) in false colour, with a scale bar
// labelled with the cut sizes at its ends under the image.
void write_cut_map(const std::string& path, const GatherPoints& gather, const LightcutsResult& result);

}  // namespace mrcs
