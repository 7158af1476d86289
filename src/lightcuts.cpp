#include "mrcs/lightcuts.h"

#include "mrcs/false_colour.h"
#include "mrcs/full_renderer.h"
#include "mrcs/progress.h"
#include "mrcs/render_observer.h"
#include "mrcs/rng.h"
#include "mrcs/sampling.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <queue>

namespace mrcs {

namespace {

using Node = LightTree::Node;

LightTree::Kind tree_of(Vpl::Kind kind) {
    switch (kind) {
    case Vpl::Kind::Cosine:
    case Vpl::Kind::Glossy: return LightTree::Kind::Oriented;
    case Vpl::Kind::Point:
    case Vpl::Kind::Spot: return LightTree::Kind::Omni;
    case Vpl::Kind::Directional: break;
    }
    return LightTree::Kind::Directional;
}

float angle_between(const vec3& a, const vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

// A cone of directions: every direction within `angle` of `axis` (angle >= pi: all of them).
struct Cone {
    vec3 axis{0, 0, 1};
    float angle = 0.0f;
};

// The smallest cone around two cones (PBRT-v4's DirectionCone::Union).
Cone merge(const Cone& a, const Cone& b) {
    if (a.angle >= kPi || b.angle >= kPi) return {a.axis, kPi};
    const float between = angle_between(a.axis, b.axis);
    if (between + b.angle <= a.angle) return a;
    if (between + a.angle <= b.angle) return b;
    const float angle = 0.5f * (a.angle + between + b.angle);
    const vec3 across = b.axis - glm::dot(a.axis, b.axis) * a.axis;
    const float length = glm::length(across);
    if (angle >= kPi || !(length > 0.0f)) return {a.axis, kPi};
    const float turn = angle - a.angle;
    return {glm::normalize(std::cos(turn) * a.axis + std::sin(turn) * (across / length)), angle};
}

Bounds merge(Bounds a, const Bounds& b) {
    a.extend(b.lower);
    a.extend(b.upper);
    return a;
}

// What the similarity metric needs of a set of lights, gathered one light or one set at a time.
struct Cluster {
    Bounds box;
    Cone cone;
    float power = 0.0f;  // luminance of the summed flux
    bool empty = true;

    void add(const Vpl& vpl) {
        const Cone own{vpl.normal, 0.0f};
        box.extend(vpl.position);
        cone = empty ? own : merge(cone, own);
        power += luminance(vpl.flux);
        empty = false;
    }
    // The paper's I_C (alpha_C^2 + c^2 (1 - cos beta_C)^2); a kind's missing term is zero.
    float metric(LightTree::Kind kind, float diagonal) const {
        const float alpha = kind == LightTree::Kind::Directional ? 0.0f : box.diagonal();
        const float spread = kind == LightTree::Kind::Omni ? 0.0f : diagonal * (1.0f - std::cos(std::min(cone.angle, kPi)));
        return power * (alpha * alpha + spread * spread);
    }
};

// Top-down construction. Each node's lights are sorted along each candidate axis (position x, y,
// z; normal x, y, z) and cut where the two halves' summed metric is smallest, ties going to the
// more even cut. Chosen over greedy agglomeration because it needs no nearest-neighbour
// structure over a metric that mixes position and direction, costs O(n log^2 n) on balanced
// trees and is deterministic by construction. Measured on one core: 0.7 s for 40k VPLs, 3.6 s
// for 120k, 170 s for 2.6M (binned cuts instead of sorts would be the next step up).
class TreeBuilder {
public:
    TreeBuilder(const std::vector<Vpl>& vpls, LightTree::Kind kind, float diagonal)
        : vpls_(vpls), kind_(kind), diagonal_(diagonal) {}

    LightTree build(std::vector<uint32_t> lights, uint64_t seed) {
        LightTree tree;
        tree.kind = kind_;
        if (lights.empty()) return tree;
        tree.nodes.reserve(2 * lights.size() - 1);
        // Preorder: a node's children come after it, so aggregates are filled in reverse.
        struct Range {
            uint32_t node, begin, end;
        };
        std::vector<Range> stack{{0, 0, static_cast<uint32_t>(lights.size())}};
        tree.nodes.emplace_back();
        while (!stack.empty()) {
            const Range r = stack.back();
            stack.pop_back();
            if (r.end - r.begin == 1) {
                set_leaf(tree.nodes[r.node], lights[r.begin]);
                continue;
            }
            const uint32_t mid = split(lights, r.begin, r.end);
            const uint32_t left = static_cast<uint32_t>(tree.nodes.size());
            tree.nodes.emplace_back();
            tree.nodes.emplace_back();
            tree.nodes[r.node].left = left;
            tree.nodes[r.node].right = left + 1;
            stack.push_back({left + 1, mid, r.end});
            stack.push_back({left, r.begin, mid});
        }
        for (size_t k = tree.nodes.size(); k-- > 0;)
            if (!tree.nodes[k].leaf()) set_inner(tree, static_cast<uint32_t>(k), seed);
        return tree;
    }

private:
    void set_leaf(Node& node, uint32_t j) const {
        const Vpl& vpl = vpls_[j];
        if (kind_ != LightTree::Kind::Directional) node.box.extend(vpl.position);
        if (kind_ != LightTree::Kind::Omni) node.cone_axis = vpl.normal;
        node.flux = vpl.flux;
        const EmissionBound e = emission_bound(vpl);
        node.diffuse_peak = e.diffuse;
        node.specular_peak = e.specular;
        node.representative = node.first_vpl = j;
    }

    // Aggregates of an inner node from its children; the representative is one of theirs, drawn
    // in proportion to their luminance, so that each light is the root's with probability in
    // proportion to its own.
    void set_inner(LightTree& tree, uint32_t k, uint64_t seed) const {
        Node& node = tree.nodes[k];
        const Node &a = tree.nodes[node.left], &b = tree.nodes[node.right];
        node.box = merge(a.box, b.box);
        const Cone cone = merge(Cone{a.cone_axis, a.cone_angle}, Cone{b.cone_axis, b.cone_angle});
        node.cone_axis = cone.axis;
        node.cone_angle = cone.angle;
        node.flux = a.flux + b.flux;
        node.diffuse_peak = std::max(a.diffuse_peak, b.diffuse_peak);
        node.specular_peak = std::max(a.specular_peak, b.specular_peak);
        node.first_vpl = std::min(a.first_vpl, b.first_vpl);
        const float wa = luminance(a.flux), wb = luminance(b.flux);
        const float p_left = wa + wb > 0.0f ? wa / (wa + wb) : 0.5f;
        Rng rng(hash_key(seed, static_cast<uint64_t>(kind_), k));
        node.representative = rng.uniform() < p_left ? a.representative : b.representative;
    }

    float key(uint32_t j, int axis) const {
        return axis < 3 ? vpls_[j].position[axis] : vpls_[j].normal[axis - 3];
    }

    // Sorts lights[begin, end) along the best axis and returns where to cut it.
    uint32_t split(std::vector<uint32_t>& lights, uint32_t begin, uint32_t end) {
        const uint32_t n = end - begin;
        const int first_axis = kind_ == LightTree::Kind::Directional ? 3 : 0;
        const int last_axis = kind_ == LightTree::Kind::Omni ? 3 : 6;
        float best_cost = std::numeric_limits<float>::infinity();
        uint32_t best_cut = n / 2, best_imbalance = n;
        int best_axis = -1;
        sorted_.resize(n);
        suffix_.resize(n);
        for (int axis = first_axis; axis < last_axis; ++axis) {
            std::copy(lights.begin() + begin, lights.begin() + end, sorted_.begin());
            sort_along(sorted_, axis);
            Cluster right;
            for (uint32_t i = n; i-- > 1;) {
                right.add(vpls_[sorted_[i]]);
                suffix_[i] = right.metric(kind_, diagonal_);
            }
            Cluster left;
            for (uint32_t cut = 1; cut < n; ++cut) {
                left.add(vpls_[sorted_[cut - 1]]);
                const float cost = left.metric(kind_, diagonal_) + suffix_[cut];
                const uint32_t imbalance = cut > n - cut ? 2 * cut - n : n - 2 * cut;
                if (cost < best_cost || (cost == best_cost && imbalance < best_imbalance)) {
                    best_cost = cost;
                    best_cut = cut;
                    best_imbalance = imbalance;
                    best_axis = axis;
                }
            }
        }
        // NaN or infinite metrics (absurd fluxes) leave no best axis: cut the VPL order in half.
        if (best_axis >= 0) {
            std::vector<uint32_t> range(lights.begin() + begin, lights.begin() + end);
            sort_along(range, best_axis);
            std::copy(range.begin(), range.end(), lights.begin() + begin);
        }
        return begin + best_cut;
    }

    // By the key along the axis, ties by VPL index, so the order never depends on the sort.
    void sort_along(std::vector<uint32_t>& lights, int axis) const {
        std::sort(lights.begin(), lights.end(), [&](uint32_t a, uint32_t b) {
            const float ka = key(a, axis), kb = key(b, axis);
            return ka < kb || (ka == kb && a < b);
        });
    }

    const std::vector<Vpl>& vpls_;
    LightTree::Kind kind_;
    float diagonal_;
    std::vector<uint32_t> sorted_;
    std::vector<float> suffix_;
};

// Float rounding in the bound's cosines and distances must never take it under a light's
// contribution as unshadowed_contribution computes it: a grazing light whose cosine rounds to
// just above 0 there still has a bound above 0, and the bound is raised by a relative margin.
constexpr float kCosineSlack = 1e-5f;
constexpr float kBoundMargin = 1.0f + 1e-4f;

float cosine_bound(float cosine) { return glm::clamp(cosine + kCosineSlack, 0.0f, 1.0f); }

// The largest cosine between `axis` and the direction from `from` to a point of `box` (negative
// when the whole box is behind the plane through `from` across `axis`): the box is bounded by a
// box in a frame around the axis, where the cosine z / |v| is largest at the highest z and the
// smallest distance from the axis (or, when every z < 0, the largest).
float max_cosine_towards(const vec3& axis, const Bounds& box, const vec3& from) {
    const Frame frame(axis);
    const vec3 centre = 0.5f * (box.lower + box.upper) - from, half = 0.5f * (box.upper - box.lower);
    auto span = [&](const vec3& e) {
        const float mid = glm::dot(e, centre), reach = glm::dot(glm::abs(e), half);
        return vec2(mid - reach, mid + reach);
    };
    const vec2 x = span(frame.t), y = span(frame.b), z = span(frame.n);
    auto nearest = [](const vec2& s) { return s.x > 0.0f ? s.x : s.y < 0.0f ? -s.y : 0.0f; };
    auto farthest = [](const vec2& s) { return std::max(std::abs(s.x), std::abs(s.y)); };
    if (z.y > 0.0f) {
        const float rho = glm::length(vec2(nearest(x), nearest(y)));
        return z.y / glm::length(vec2(z.y, rho));
    }
    const float rho = glm::length(vec2(farthest(x), farthest(y)));
    return rho > 0.0f ? z.y / glm::length(vec2(z.y, rho)) : (z.y < 0.0f ? -1.0f : 1.0f);
}

// The largest cosine between `axis` and a direction of the cone.
float max_cosine_within(const vec3& axis, const vec3& cone_axis, float cone_angle) {
    return std::cos(std::max(0.0f, angle_between(axis, cone_axis) - cone_angle));
}

float squared_distance(const Bounds& box, const vec3& x) {
    const vec3 outside = glm::max(glm::max(box.lower - x, x - box.upper), vec3(0.0f));
    return glm::dot(outside, outside);
}

// A GGX lobe's largest D(h) V cos over one direction with the other's cosine fixed at cos_fixed > 0:
// the height-correlated V is at most 1 / (4 cos_fixed cos_free) and 1 / (2 alpha (cos_fixed + cos_free)),
// so V cos_free is at most the smaller of 1 / (4 cos_fixed) and 1 / (2 alpha).
float specular_peak(float alpha, float cos_fixed, float largest_d) {
    return largest_d * std::min(0.25f / cos_fixed, 0.5f / alpha);
}

// Schlick's F is at most 1 for the dielectric's f0 = 0.04 and max(1, base colour) for a metal's.
Color fresnel_bound(const Brdf& b) {
    return Color(1.0f - b.metallic) + b.metallic * glm::max(Color(1.0f), b.base_color);
}

// Margin of the half-vector angle (radians) against float rounding in h and its cosine.
constexpr float kAngleSlack = 1e-3f;

// The largest f(wo, wi) cos(n, wi) of a glossy BRDF over the directions wi of a cone, per channel;
// receive bounds cos(n, wi) over them. The diffuse lobe is at most (1 - metallic) base / pi times
// that cosine. The half vector h of wo and wi is the midpoint of their arc; the mirror direction
// of wo has h = n; midpoints of two arcs from wo are at least half as far apart as their ends
// (Toponogov: the sphere is fatter than the plane), so h is at least half the cone's angular
// distance from the mirror direction away from n, which bounds D(h).
Color material_bound(const Brdf& b, const vec3& n, const vec3& wo, const vec3& axis, float angle, float receive) {
    const float cos_o = glm::dot(n, wo);
    if (!(cos_o > 0.0f)) return Color(0.0f);
    const float alpha = b.alpha();
    const vec3 mirror = 2.0f * cos_o * n - wo;
    const float off = 0.5f * std::max(0.0f, angle_between(mirror, axis) - angle) - kAngleSlack;
    const float largest_d = off > 0.0f ? ggx::distribution(alpha, std::cos(off), std::sin(off) * std::sin(off))
                                       : ggx::distribution(alpha, 1.0f, 0.0f);
    const Color diffuse = (1.0f - b.metallic) * b.base_color * kInvPi;
    return diffuse * receive + fresnel_bound(b) * specular_peak(alpha, cos_o, largest_d);
}

// The cone of directions from x into the box: around its centre, out to its bounding sphere (all
// directions from inside it).
void cone_towards(const Bounds& box, const vec3& x, vec3& axis, float& angle) {
    const vec3 to_centre = 0.5f * (box.lower + box.upper) - x;
    const float distance = glm::length(to_centre), radius = 0.5f * box.diagonal();
    axis = distance > 0.0f ? to_centre / distance : vec3(0.0f, 0.0f, 1.0f);
    angle = distance > radius * (1.0f + 1e-4f) ? std::asin(glm::min(1.0f, radius / distance)) + kAngleSlack : kPi;
}

// One node of a gather point's cut.
struct CutEntry {
    uint8_t tree;
    uint32_t node;
    Color estimate;   // with visibility
    float bound;      // luminance of node_bound; 0 for a leaf, which is exact
    bool traced;      // whether a ray went to the representative (else its contribution was 0)
    bool visible;
};

class CutFinder {
public:
    CutFinder(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls, const LightTrees& trees,
              const LightcutsOptions& options)
        : tracer_(tracer), g_(g), vpls_(vpls), trees_(trees), options_(options),
          clamp2_(options.clamp_distance * options.clamp_distance) {}

    // The gather point's value (the cut's estimates summed in VPL order, in double) and cut size.
    dvec3 shade(uint32_t i, uint32_t& cut_size) {
        cut_.clear();
        heap_.clear();
        dvec3 total(0.0);
        for (uint8_t t = 0; t < trees_.size(); ++t)
            if (!trees_[t].nodes.empty()) total += dvec3(add(i, t, 0, nullptr));
        while (!heap_.empty() && cut_.size() < static_cast<size_t>(options_.max_cut)) {
            const uint32_t top = heap_.front();
            const CutEntry parent = cut_[top];
            if (parent.bound <= options_.error * std::max(0.0, luminance(Color(total)))) break;
            std::pop_heap(heap_.begin(), heap_.end(), by_bound());
            heap_.pop_back();
            const Node& node = trees_[parent.tree].nodes[parent.node];
            total -= dvec3(parent.estimate);
            total += dvec3(replace(i, top, parent, node.left));
            total += dvec3(add(i, parent.tree, node.right, &parent));
        }
        cut_size = static_cast<uint32_t>(cut_.size());
        // In VPL order: with every node a leaf, the same sums in the same order as render_full.
        std::sort(cut_.begin(), cut_.end(), [&](const CutEntry& a, const CutEntry& b) {
            return trees_[a.tree].nodes[a.node].first_vpl < trees_[b.tree].nodes[b.node].first_vpl;
        });
        dvec3 sum(0.0);
        for (const CutEntry& e : cut_) sum += dvec3(e.estimate);
        return sum;
    }

    uint64_t rays() const { return rays_; }

private:
    // Appends the node to the cut; returns its estimate.
    Color add(uint32_t i, uint8_t t, uint32_t k, const CutEntry* parent) {
        cut_.push_back(evaluate(i, t, k, parent));
        if (cut_.back().bound > 0.0f) push(static_cast<uint32_t>(cut_.size() - 1));
        return cut_.back().estimate;
    }
    // Puts the node in the parent's slot of the cut; returns its estimate.
    Color replace(uint32_t i, uint32_t slot, const CutEntry& parent, uint32_t k) {
        cut_[slot] = evaluate(i, parent.tree, k, &parent);
        if (cut_[slot].bound > 0.0f) push(slot);
        return cut_[slot].estimate;
    }
    void push(uint32_t slot) {
        heap_.push_back(slot);
        std::push_heap(heap_.begin(), heap_.end(), by_bound());
    }
    // heap_ is a max-heap on the bound of the cut entries it points to.
    struct ByBound {
        const std::vector<CutEntry>& cut;
        bool operator()(uint32_t a, uint32_t b) const { return cut[a].bound < cut[b].bound; }
    };
    ByBound by_bound() const { return {cut_}; }

    CutEntry evaluate(uint32_t i, uint8_t t, uint32_t k, const CutEntry* parent) {
        const LightTree& tree = trees_[t];
        const Node& node = tree.nodes[k];
        const vec3& x = g_.position[i];
        const vec3& n = g_.shading_normal[i];
        CutEntry e{t, k, Color(0.0f), 0.0f, false, false};
        const Color unshadowed = node_unshadowed_estimate(node, vpls_, x, n, g_.weight[i], clamp2_, g_.glossy(i), g_.outgoing[i]);
        if (!is_black(unshadowed)) {
            const bool shared = parent && parent->traced &&
                                tree.nodes[parent->node].representative == node.representative;
            if (shared) {
                e.visible = parent->visible;
            } else {
                const RayTracer::Segment s = shadow_segment(tracer_, x, g_.geometric_normal[i], vpls_[node.representative]);
                e.visible = !tracer_.occluded(s.origin, s.direction, s.tfar);
                ++rays_;
            }
            e.traced = true;
            if (e.visible) e.estimate = unshadowed;
        }
        if (!node.leaf())
            e.bound = luminance(node_bound(tree, node, x, n, g_.weight[i], clamp2_, g_.glossy(i), g_.outgoing[i]));
        return e;
    }

    const RayTracer& tracer_;
    const GatherPoints& g_;
    const std::vector<Vpl>& vpls_;
    const LightTrees& trees_;
    const LightcutsOptions& options_;
    float clamp2_;
    std::vector<CutEntry> cut_;
    std::vector<uint32_t> heap_;  // slots of cut_ whose node can be refined, a max-heap on bound
    uint64_t rays_ = 0;
};

// The q-quantile of a sorted list (nearest rank).
double quantile(const std::vector<uint32_t>& sorted, double q) {
    return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()))];
}

}  // namespace

float intensity_per_flux(LightTree::Kind kind) {
    switch (kind) {
    case LightTree::Kind::Oriented: return kInvPi;
    case LightTree::Kind::Omni: return 0.25f * kInvPi;
    case LightTree::Kind::Directional: break;
    }
    return 1.0f;
}

LightTrees build_light_trees(const std::vector<Vpl>& vpls, float scene_diagonal, uint64_t seed) {
    std::array<std::vector<uint32_t>, 3> lights;
    for (uint32_t j = 0; j < vpls.size(); ++j) lights[static_cast<size_t>(tree_of(vpls[j].kind))].push_back(j);
    LightTrees trees;
    for (size_t t = 0; t < trees.size(); ++t)
        trees[t] = TreeBuilder(vpls, static_cast<LightTree::Kind>(t), scene_diagonal).build(std::move(lights[t]), seed);
    return trees;
}

EmissionBound emission_bound(const Vpl& vpl) {
    if (vpl.kind != Vpl::Kind::Glossy) return {intensity_per_flux(tree_of(vpl.kind)), 0.0f};
    const Brdf& b = vpl.brdf;
    const float cos_in = glm::dot(vpl.normal, vpl.incident);
    if (!(cos_in > 0.0f)) return {0.0f, 0.0f};  // it emits nothing
    const float alpha = b.alpha();
    return {(1.0f - b.metallic) * max_component(b.base_color) * kInvPi,
            max_component(fresnel_bound(b)) * specular_peak(alpha, cos_in, ggx::distribution(alpha, 1.0f, 0.0f))};
}

Color node_bound(const LightTree& tree, const Node& node, const vec3& x, const vec3& n_x, const Color& weight,
                 float clamp2, const Brdf* brdf, const vec3& outgoing) {
    float receive, geometry;  // bounds of the receiving cosine and of emission / distance^2
    vec3 axis;                // the cone of directions from x towards the lights (a glossy receiver's bound)
    float angle;
    // Glossy lights' intensity per flux is at most diffuse_peak x their cosine + specular_peak.
    const bool glossy_lights = node.specular_peak > 0.0f;
    if (tree.kind == LightTree::Kind::Directional) {
        receive = cosine_bound(max_cosine_within(-n_x, node.cone_axis, node.cone_angle));
        geometry = 1.0f;
        axis = -node.cone_axis;
        angle = node.cone_angle + kAngleSlack;
    } else {
        receive = cosine_bound(max_cosine_towards(n_x, node.box, x));
        float emit = 1.0f;
        if (tree.kind == LightTree::Kind::Oriented) {
            const float towards_x = std::acos(glm::clamp(max_cosine_towards(-node.cone_axis, node.box, x), -1.0f, 1.0f));
            emit = cosine_bound(std::cos(std::max(0.0f, towards_x - node.cone_angle)));
        }
        const float d2 = std::max(squared_distance(node.box, x), clamp2);  // infinite at distance 0 unclamped
        geometry = glossy_lights ? (node.diffuse_peak * emit + (emit > 0.0f ? node.specular_peak : 0.0f)) / d2 : emit / d2;
        if (brdf) cone_towards(node.box, x, axis, angle);
    }
    if (receive == 0.0f || geometry == 0.0f) return Color(0.0f);
    const float per_flux = glossy_lights ? 1.0f : intensity_per_flux(tree.kind);
    const Color light = weight * node.flux;
    Color bound;
    if (!brdf) {  // Lambertian: the weight holds albedo / pi, the material bound is the cosine's
        const float scale = receive * geometry * per_flux * kBoundMargin;
        for (int c = 0; c < 3; ++c) bound[c] = light[c] > 0.0f ? light[c] * scale : 0.0f;
    } else {
        const Color material = material_bound(*brdf, n_x, outgoing, axis, angle, receive);
        const float scale = geometry * per_flux * kBoundMargin;
        for (int c = 0; c < 3; ++c) bound[c] = light[c] > 0.0f ? light[c] * material[c] * scale : 0.0f;
    }
    return bound;
}

Color node_unshadowed_estimate(const Node& node, const std::vector<Vpl>& vpls, const vec3& x, const vec3& n_x,
                               const Color& weight, float clamp2, const Brdf* brdf, const vec3& outgoing) {
    Vpl representative = vpls[node.representative];
    representative.flux = node.flux;
    return unshadowed_contribution(representative, x, n_x, weight, clamp2, brdf, outgoing);
}

LightcutsResult render_lightcuts(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                                 const LightcutsOptions& options, float scene_diagonal, bool show_progress,
                                 const Ranks& ranks) {
    if (!(options.error >= 0.0f)) throw Error("--lightcuts-error must be at least 0");
    if (options.max_cut < 1) throw Error("--max-cut must be at least 1");
    LightcutsResult result;
    const auto start = std::chrono::steady_clock::now();
    const LightTrees trees = build_light_trees(vpls, scene_diagonal, options.seed);
    result.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (size_t t = 0; t < trees.size(); ++t) result.nodes_per_tree[t] = trees[t].nodes.size();

    const std::vector<size_t> tiles = ranks.owned(g.tiles());
    std::vector<dvec3> point_sum(g.size(), dvec3(0.0));
    std::vector<uint32_t> cut_size(g.size(), 0);
    std::vector<uint64_t> tile_rays(tiles.size(), 0);
    Progress progress("lightcuts", show_progress ? tiles.size() : 0);
    RenderObserver* const observer = current_observer();
    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t k) {
        CutFinder finder(tracer, g, vpls, trees, options);
        for (uint32_t i = g.tile_begin[tiles[k]]; i < g.tile_begin[tiles[k] + 1]; ++i)
            point_sum[i] = finder.shade(i, cut_size[i]);
        tile_rays[k] = finder.rays();
        if (observer) report_gather_tile(*observer, g, tiles[k], point_sum);
        if (show_progress) progress.advance();
    });
    for (uint64_t r : tile_rays) result.shadow_rays += r;
    result.shadow_rays = ranks.sum(result.shadow_rays);
    ranks.gather_ranges(point_sum, g.tile_begin);
    ranks.gather_ranges(cut_size, g.tile_begin);
    if (ranks.root()) {
        result.radiance = sum_per_pixel(g, point_sum);
        result.cut_size = std::move(cut_size);
    }
    return result;
}

nlohmann::json lightcuts_report(const LightcutsResult& result) {
    nlohmann::json cut = {{"mean", 0.0}, {"max", 0}, {"deciles", nlohmann::json::array()}};
    if (!result.cut_size.empty()) {
        std::vector<uint32_t> sorted = result.cut_size;
        std::sort(sorted.begin(), sorted.end());
        cut["mean"] = std::accumulate(sorted.begin(), sorted.end(), 0.0) / sorted.size();
        cut["max"] = sorted.back();
        for (int d = 1; d <= 9; ++d) cut["deciles"].push_back(quantile(sorted, d / 10.0));
    }
    return {{"cut_size", cut},
            {"nodes_per_tree",
             {{"oriented", result.nodes_per_tree[0]}, {"omni", result.nodes_per_tree[1]}, {"directional", result.nodes_per_tree[2]}}},
            {"build_seconds", result.build_seconds}};
}

void write_cut_map(const std::string& path, const GatherPoints& g, const LightcutsResult& result) {
    Image values(g.width, g.height);
    for (size_t i = 0; i < g.size(); ++i)
        values.at(g.pixel[i] % g.width, g.pixel[i] / g.width).r +=
            static_cast<float>(result.cut_size[i]) / g.pixel_count[g.pixel[i]];
    const uint32_t largest = result.cut_size.empty() ? 0 : *std::max_element(result.cut_size.begin(), result.cut_size.end());
    write_false_colour_map(path, values, largest);
}

}  // namespace mrcs
