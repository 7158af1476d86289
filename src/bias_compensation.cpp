#include "mrcs/bias_compensation.h"

#include "mrcs/full_renderer.h"
#include "mrcs/progress.h"
#include "mrcs/rng.h"
#include "mrcs/sampling.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <optional>

namespace mrcs {

// The estimator. At gather point x the render sums, over the VPLs j of levels 0..L,
//   (rho_x/pi) I_j cos_x / max(d^2, r^2) V = (rho_x/pi) I_j cos_x / d^2 V  -  (rho_x/pi) I_j cos_x / d^2 (1 - d^2/r^2)_+ V.
// The VPLs of level k stand for L_k, the radiance leaving surfaces after k reflections (L_0 = Le),
// so what the clamp removes is, y(w) being the first surface along w and d = |y - x|,
//   R_L(x) = (rho_x/pi) Int sum_{k<=L} L_k(y -> x) (1 - d^2/r^2)_+ cos_x dw.
// One direction of pdf cos_x/pi (around the shading normal, as the render's cos_x) estimates it as
//   rho_x (1 - d^2/r^2)_+ Lhat_L(y -> x),   Lhat_m(y -> x) = Le(y) + [m >= 1] (rho_y/pi) U_{m-1}(y),
// where U_{m-1}(y), the unclamped light at y of the VPLs of levels 0..m-1 (sum_{1<=k<=m} L_k(y) =
// (rho_y/pi) U_{m-1}(y)), is their clamped sum at y plus what the clamp removes there, estimated the
// same way one level shallower. Level m's VPLs never light y (that light is bounce m+1 at x), so
// no bounce is counted twice; the last gather (m = 0) takes Le alone, so none is missed. Le(y) is
// zero on an emitter's back face, as the one-sided level-0 VPLs are. Suns are never clamped:
// nothing of theirs is removed, and a gather ray that misses adds nothing. A punctual light cannot
// be hit by a gather ray: at x its removed share, I cos_x / d^2 (1 - d^2/r^2)_+ V, is added
// exactly with its own shadow ray; in U(y) its term is simply left unclamped. The value written
// is weight . (those two), weight = rho_x / (pi n) (n its pixel's samples), since (rho_x/pi) pi = rho_x.
// A glossy surface (x or y) takes f(w_o, w) in place of rho/pi: its gather direction is drawn from
// its BRDF (weight f cos / pdf), its clamped sum evaluates f towards each light, and its value is in
// the units of its weight 1 / n.

namespace {

bool is_punctual(const Vpl& v) { return v.kind == Vpl::Kind::Point || v.kind == Vpl::Kind::Spot; }

// A surface point that receives light: Lambertian (brdf null: the caller applies albedo / pi) or
// glossy, seen from `outgoing`.
struct Receiver {
    vec3 position, shading_normal, geometric_normal;
    const Brdf* brdf = nullptr;
    vec3 outgoing{0.0f};
};

class Compensator {
public:
    Compensator(const RayTracer& tracer, const Scene& scene, const std::vector<Vpl>& lights, const CompensationOptions& o)
        : tracer_(tracer), scene_(scene), lights_(lights), r_(o.clamp_distance), r2_(o.clamp_distance * o.clamp_distance),
          levels_(o.levels), key_(hash_key(o.seed, 0xb1a5)) {
        // The lights' indices by level (a stable counting sort), so that levels <= k are a prefix.
        int top = 0;
        for (const Vpl& v : lights) top = std::max<int>(top, v.level);
        std::vector<uint32_t> next(top + 2, 0);
        for (const Vpl& v : lights) ++next[v.level + 1];
        for (int k = 1; k <= top + 1; ++k) next[k] += next[k - 1];
        level_end_.assign(next.begin() + 1, next.end());
        by_level_.resize(lights.size());
        for (uint32_t j = 0; j < lights.size(); ++j) {
            by_level_[next[lights[j].level]++] = j;
            if (is_punctual(lights[j])) punctual_.push_back(j);
        }
    }

    // What the clamp removed at gather point i, before its weight.
    Color removed_at(const GatherPoints& g, uint32_t i, uint64_t& rays) const {
        const Receiver x{g.position[i], g.shading_normal[i], g.geometric_normal[i], g.glossy(i), g.outgoing[i]};
        return removed_from_punctual(x, rays) + gathered(x, levels_, i, 0, rays);
    }

private:
    // Sum of term(light) over the listed lights that p sees, their shadow rays traced as streams.
    template <class Term>
    Color visible_sum(const Receiver& p, const uint32_t* which, size_t count, Term term, uint64_t& rays) const {
        constexpr size_t kStream = 256;
        ShadowRay stream[kStream];
        Color value[kStream];
        Color sum(0.0f);
        size_t queued = 0;
        auto trace = [&] {
            tracer_.occluded_stream(stream, queued);
            rays += queued;
            for (size_t k = 0; k < queued; ++k)
                if (!stream[k].occluded()) sum += value[k];
            queued = 0;
        };
        for (size_t k = 0; k < count; ++k) {
            const Vpl& v = lights_[which[k]];
            const Color c = term(v);
            if (is_black(c)) continue;
            const RayTracer::Segment seg = shadow_segment(tracer_, p.position, p.geometric_normal, v);
            stream[queued] = make_shadow_ray(seg.origin, seg.direction, seg.tfar);
            value[queued++] = c;
            if (queued == kStream) trace();
        }
        if (queued > 0) trace();
        return sum;
    }

    // sum over punctual lights of I cos / d^2 (1 - d^2/r^2)_+ V at p.
    Color removed_from_punctual(const Receiver& p, uint64_t& rays) const {
        return visible_sum(p, punctual_.data(), punctual_.size(), [&](const Vpl& v) {
            const vec3 w = p.position - v.position;
            const float removed = 1.0f - glm::dot(w, w) / r2_;
            if (!(removed > 0.0f)) return Color(0.0f);
            return unshadowed_contribution(v, p.position, p.shading_normal, Color(1.0f), 0.0f, p.brdf, p.outgoing) * removed;
        }, rays);
    }

    // The clamped sum at p of the lights of levels <= deepest, punctual ones unclamped.
    Color clamped_sum(const Receiver& p, int deepest, uint64_t& rays) const {
        const size_t count = level_end_[std::min<size_t>(deepest, level_end_.size() - 1)];
        return visible_sum(p, by_level_.data(), count, [&](const Vpl& v) {
            return unshadowed_contribution(v, p.position, p.shading_normal, Color(1.0f), is_punctual(v) ? 0.0f : r2_,
                                           p.brdf, p.outgoing);
        }, rays);
    }

    // Lambertian p: pi (1 - d^2/r^2)_+ Lhat_deepest(y -> p) along one cosine direction from p; glossy
    // p: (f cos / pdf) (1 - d^2/r^2)_+ Lhat_deepest(y -> p) along one direction drawn from its BRDF.
    Color gathered(const Receiver& p, int deepest, uint32_t index, int depth, uint64_t& rays) const {
        Rng rng(hash_key(key_, index, static_cast<uint64_t>(depth)));
        vec3 d;
        Color throughput(1.0f);  // glossy p: f cos / pdf
        if (!p.brdf) {
            d = glm::normalize(Frame(p.shading_normal).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform())));
        } else {
            const float u1 = rng.uniform(), u2 = rng.uniform(), lobe = rng.uniform();
            const std::optional<Brdf::Sample> s = p.brdf->sample(p.shading_normal, p.outgoing, vec2(u1, u2), lobe);
            if (!s) return Color(0.0f);
            d = s->wi;
            throughput = s->weight;
        }
        ++rays;
        // Nothing farther than r from p is compensated; the origin's offset is within epsilon of p.
        const Hit hit = tracer_.intersect(tracer_.offset_origin(p.position, p.geometric_normal, d), d, r_ + tracer_.epsilon());
        if (!hit.valid) return Color(0.0f);
        const SurfaceHit y = scene_.surface_at(hit.triangle, hit.u, hit.v, d);
        const vec3 w = y.position - p.position;
        const float removed = 1.0f - glm::dot(w, w) / r2_;
        if (!(removed > 0.0f)) return Color(0.0f);
        if (!p.brdf) {
            Color radiance = kPi * y.emission;
            if (deepest >= 1 && reflects(y)) radiance += reflected_pi(y, d, deepest, index, depth, rays);
            return radiance * removed;
        }
        Color radiance = y.emission;
        if (deepest >= 1 && reflects(y)) radiance += kInvPi * reflected_pi(y, d, deepest, index, depth, rays);
        return throughput * radiance * removed;
    }

    // pi x the estimated radiance y reflects back along -d (towards the point it was found from) of
    // the lights of levels below `deepest`.
    Color reflected_pi(const SurfaceHit& y, const vec3& d, int deepest, uint32_t index, int depth, uint64_t& rays) const {
        const bool lambertian = y.brdf.is_lambertian();
        const Receiver q{y.position, y.shading_normal, y.geometric_normal, lambertian ? nullptr : &y.brdf, -d};
        const Color light = clamped_sum(q, deepest - 1, rays) + gathered(q, deepest - 1, index, depth + 1, rays);
        return lambertian ? y.albedo * light : kPi * light;
    }

    const RayTracer& tracer_;
    const Scene& scene_;
    const std::vector<Vpl>& lights_;
    float r_, r2_;
    int levels_;
    uint64_t key_;
    std::vector<uint32_t> by_level_, level_end_, punctual_;  // level_end_[k]: lights of levels <= k
};

// Whether the clamp removes anything at all from these lights.
bool clamps(const std::vector<Vpl>& lights, const CompensationOptions& options) {
    return options.clamp_distance > 0.0f && !lights.empty();
}

// The weighted compensation of gather points [begin, end) into out[0, end - begin); its rays.
uint64_t compensate_range(const Compensator& compensator, const GatherPoints& gather, uint32_t begin, uint32_t end,
                          dvec3* out) {
    uint64_t rays = 0;
    for (uint32_t i = begin; i < end; ++i) out[i - begin] = dvec3(gather.weight[i] * compensator.removed_at(gather, i, rays));
    return rays;
}

}  // namespace

uint64_t compensate_tile(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather, uint32_t begin,
                         uint32_t end, const std::vector<Vpl>& lights, const CompensationOptions& options, dvec3* out) {
    std::fill(out, out + (end - begin), dvec3(0.0));
    if (!clamps(lights, options)) return 0;
    return compensate_range(Compensator(tracer, scene, lights, options), gather, begin, end, out);
}

CompensationResult compensate_bias(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather,
                                   const std::vector<Vpl>& lights, const CompensationOptions& options,
                                   bool show_progress, const Ranks& ranks) {
    return compensate_bias(tracer, scene, gather, {&lights}, std::vector<uint32_t>(gather.size(), 0), options,
                           show_progress, ranks);
}

CompensationResult compensate_bias(const RayTracer& tracer, const Scene& scene, const GatherPoints& gather,
                                   const LightSets& sets, const std::vector<uint32_t>& set_of_point,
                                   const CompensationOptions& options, bool show_progress, const Ranks& ranks) {
    CompensationResult result;
    result.value.assign(gather.size(), dvec3(0.0));
    // One compensator per set for every tile: its index of the lights by level is O(lights) to build.
    std::vector<std::optional<Compensator>> compensators(sets.size());
    for (size_t s = 0; s < sets.size(); ++s)
        if (clamps(*sets[s], options)) compensators[s].emplace(tracer, scene, *sets[s], options);
    const std::vector<size_t> tiles = ranks.owned(gather.tiles());
    std::vector<uint64_t> tile_rays(tiles.size(), 0);
    Progress progress("bias compensation", show_progress ? tiles.size() : 0);
    tbb::parallel_for(size_t(0), tiles.size(), [&](size_t k) {
        for (uint32_t i = gather.tile_begin[tiles[k]]; i < gather.tile_begin[tiles[k] + 1]; ++i)
            if (const std::optional<Compensator>& c = compensators[set_of_point[i]])
                tile_rays[k] += compensate_range(*c, gather, i, i + 1, result.value.data() + i);
        if (show_progress) progress.advance();
    });
    for (uint64_t r : tile_rays) result.rays += r;
    result.rays = ranks.sum(result.rays);
    ranks.gather_ranges(result.value, gather.tile_begin);
    return result;
}

}  // namespace mrcs
