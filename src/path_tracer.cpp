#include "mrcs/path_tracer.h"

#include "mrcs/gather.h"
#include "mrcs/progress.h"
#include "mrcs/rng.h"
#include "mrcs/sampling.h"
#include "mrcs/vpl.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace mrcs {

namespace {

// Picks an area light in proportion to its power, then a point uniformly on it by area.
class AreaLightSampler {
public:
    explicit AreaLightSampler(const Scene& scene) : scene_(scene), light_of_(scene.triangles.size(), -1) {
        double total = 0.0;
        for (const AreaLight& l : scene.area_lights) {
            for (uint32_t t : l.triangles) light_of_[t] = static_cast<int>(light_cdf_.size());
            total += static_cast<double>(max_component(l.radiance)) * l.area;
            light_cdf_.push_back(total);
            std::vector<double> cdf;
            double a = 0.0;
            for (uint32_t t : l.triangles) cdf.push_back(a += scene.triangle_area(t));
            triangle_cdfs_.push_back(std::move(cdf));
        }
    }
    bool empty() const { return light_cdf_.empty() || light_cdf_.back() <= 0.0; }

    // A point y on a light with its front normal, radiance and pdf with respect to area.
    struct Sample { vec3 position, normal; Color radiance; float pdf_area; };
    Sample sample(Rng& rng) const {
        const size_t li = pick(light_cdf_, rng.uniform_double() * light_cdf_.back());
        const double p_light = (light_cdf_[li] - (li ? light_cdf_[li - 1] : 0.0)) / light_cdf_.back();
        const AreaLight& light = scene_.area_lights[li];
        const std::vector<double>& cdf = triangle_cdfs_[li];
        const uint32_t t = light.triangles[pick(cdf, rng.uniform_double() * cdf.back())];
        const vec2 b = sample_triangle(rng.uniform(), rng.uniform());
        const glm::uvec3& v = scene_.triangles[t];
        Sample s;
        s.position = (1 - b.x - b.y) * scene_.positions[v.x] + b.x * scene_.positions[v.y] + b.y * scene_.positions[v.z];
        s.normal = scene_.triangle_normal(t);
        s.radiance = scene_.cut_out(t, b.x, b.y) ? Color(0.0f) : scene_.emitted(t, b.x, b.y);  // holes do not emit
        s.pdf_area = static_cast<float>(p_light / light.area);
        return s;
    }

    // The density with respect to area that sample() draws a point of triangle t with (0 off the lights).
    float pdf_area(uint32_t t) const {
        const int li = light_of_[t];
        if (li < 0 || empty()) return 0.0f;
        const double p_light = (light_cdf_[li] - (li ? light_cdf_[li - 1] : 0.0)) / light_cdf_.back();
        return static_cast<float>(p_light / scene_.area_lights[li].area);
    }

private:
    static size_t pick(const std::vector<double>& cdf, double u) {
        return std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), cdf.size() - 1);
    }
    const Scene& scene_;
    std::vector<int> light_of_;  // per triangle, its area light or -1
    std::vector<double> light_cdf_;
    std::vector<std::vector<double>> triangle_cdfs_;
};

// The power heuristic (beta 2) of a sample drawn with pdf a against the other strategy's b.
float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

class PathTracer {
public:
    PathTracer(const RayTracer& tracer, const PathTracerOptions& options)
        : tracer_(tracer), scene_(tracer.scene()), options_(options), area_(scene_) {
        for (const PunctualLight& l : scene_.punctual_lights) punctual_.push_back(punctual_vpl(l));
    }

    // Radiance along one camera ray, of which `seen` is the emission seen directly; counts every ray traced.
    dvec3 trace(const vec3& origin, const vec3& direction, Rng& rng, uint64_t& rays, Color& seen) const {
        ++rays;
        Hit hit = tracer_.intersect(origin, direction);
        seen = Color(0.0f);
        if (!hit.valid) {
            if (options_.sky) seen = options_.sky->radiance(direction);
            return dvec3(seen);
        }
        SurfaceHit s = scene_.surface_at(hit.triangle, hit.u, hit.v, direction);
        seen = s.emission;
        if (scene_.material_model == MaterialModel::Gltf) return dvec3(s.emission) + trace_brdf(s, direction, rng, rays);
        dvec3 radiance(s.emission);
        Color throughput(1.0f);
        for (int bounce = 0;; ++bounce) {
            if (is_black(s.albedo)) break;
            radiance += dvec3(throughput * s.albedo * kInvPi * direct_light(s, rng, rays));
            if (bounce == options_.max_bounces) break;
            const vec3 d = glm::normalize(Frame(s.shading_normal).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform())));
            // Cosine sampling cancels the cosine and 1/pi of the Lambertian BRDF: the weight is the albedo.
            throughput *= s.albedo;
            ++rays;
            hit = tracer_.intersect(tracer_.offset_origin(s.position, s.geometric_normal, d), d);
            if (!hit.valid) break;
            s = scene_.surface_at(hit.triangle, hit.u, hit.v, d);
        }
        return radiance;
    }

private:
    // The light reflected at s towards -direction, with glTF materials: every vertex samples its BRDF
    // and the lights, area lights and the sky weighed against the BRDF by the power heuristic (the
    // punctual lights and suns are deltas: light sampling alone reaches them).
    dvec3 trace_brdf(SurfaceHit s, vec3 direction, Rng& rng, uint64_t& rays) const {
        dvec3 radiance(0.0);
        Color throughput(1.0f);
        for (int bounce = 0;; ++bounce) {
            const vec3 wo = -direction;
            radiance += dvec3(throughput * direct_light_mis(s, wo, rng, rays));
            const float u1 = rng.uniform(), u2 = rng.uniform(), u_lobe = rng.uniform();
            const std::optional<Brdf::Sample> b = s.brdf.sample(s.shading_normal, wo, vec2(u1, u2), u_lobe);
            if (!b || is_black(b->weight)) break;
            throughput *= b->weight;
            direction = b->wi;
            ++rays;
            const Hit hit = tracer_.intersect(tracer_.offset_origin(s.position, s.geometric_normal, direction), direction);
            if (!hit.valid) {
                if (options_.sky)
                    radiance += dvec3(throughput * options_.sky->radiance(direction) *
                                      power_heuristic(b->pdf, options_.sky->pdf(direction)));
                break;
            }
            const SurfaceHit y = scene_.surface_at(hit.triangle, hit.u, hit.v, direction);
            if (!is_black(y.emission)) {
                // The area light's density of y, in solid angle at s.
                const vec3 d = y.position - s.position;
                const float cos_y = glm::abs(glm::dot(y.geometric_normal, direction));
                const float p_light = cos_y > 0.0f ? area_.pdf_area(hit.triangle) * glm::dot(d, d) / cos_y : 0.0f;
                radiance += dvec3(throughput * y.emission * power_heuristic(b->pdf, p_light));
            }
            if (bounce == options_.max_bounces) break;
            s = y;
        }
        return radiance;
    }

    // Sum over lights of f(wo, wi) . Le or I . cos_x / pdf . V, the area lights and the sky weighed
    // against BRDF sampling.
    Color direct_light_mis(const SurfaceHit& s, const vec3& wo, Rng& rng, uint64_t& rays) const {
        const vec3& n = s.shading_normal;
        Color sum(0.0f);
        for (const Vpl& light : punctual_) {
            const vec3 wi = glm::normalize(light.position - s.position);
            const Color c = unshadowed(light.intensity(-wi), light.position, s) * s.brdf.eval(n, wo, wi);
            if (!is_black(c) && visible(s, light.position, rays)) sum += c;
        }
        if (!area_.empty()) {
            const AreaLightSampler::Sample y = area_.sample(rng);
            const vec3 d = y.position - s.position;
            const float d2 = glm::dot(d, d), cos_y = -glm::dot(y.normal, d) / std::sqrt(d2);
            if (cos_y > 0.0f && d2 > 0.0f) {
                const vec3 wi = d / std::sqrt(d2);
                const float p_light = y.pdf_area * d2 / cos_y;
                const Color c = unshadowed(y.radiance * cos_y / y.pdf_area, y.position, s) * s.brdf.eval(n, wo, wi) *
                                power_heuristic(p_light, s.brdf.pdf(n, wo, wi));
                if (!is_black(c) && visible(s, y.position, rays)) sum += c;
            }
        }
        for (const DirectionalLight& sun : scene_.directional_lights) {
            const Color c = sun.irradiance * glm::max(0.0f, -glm::dot(n, sun.direction)) * s.brdf.eval(n, wo, -sun.direction);
            if (!is_black(c) && open_towards(s, -sun.direction, rays)) sum += c;
        }
        if (options_.sky) {
            const Environment::Sample d = options_.sky->sample(rng.uniform_double(), rng.uniform());
            const float cos_x = glm::dot(n, d.direction);
            if (d.pdf > 0.0f && cos_x > 0.0f) {
                const Color c = options_.sky->radiance(d.direction) * (cos_x / d.pdf) * s.brdf.eval(n, wo, d.direction) *
                                power_heuristic(d.pdf, s.brdf.pdf(n, wo, d.direction));
                if (!is_black(c) && open_towards(s, d.direction, rays)) sum += c;
            }
        }
        return sum;
    }

    // Sum over lights of I . cos_x / d^2 . V (the caller applies the BRDF).
    Color direct_light(const SurfaceHit& s, Rng& rng, uint64_t& rays) const {
        Color sum(0.0f);
        for (const Vpl& light : punctual_) {
            const Color c = unshadowed(light.intensity(glm::normalize(s.position - light.position)), light.position, s);
            if (!is_black(c) && visible(s, light.position, rays)) sum += c;
        }
        if (!area_.empty()) {
            const AreaLightSampler::Sample y = area_.sample(rng);
            const float cos_y = glm::dot(y.normal, glm::normalize(s.position - y.position));
            if (cos_y > 0.0f) {
                const Color c = unshadowed(y.radiance * cos_y / y.pdf_area, y.position, s);
                if (!is_black(c) && visible(s, y.position, rays)) sum += c;
            }
        }
        for (const DirectionalLight& sun : scene_.directional_lights) {
            const Color c = sun.irradiance * glm::max(0.0f, -glm::dot(s.shading_normal, sun.direction));
            if (!is_black(c) && open_towards(s, -sun.direction, rays)) sum += c;
        }
        if (options_.sky) {
            const Environment::Sample d = options_.sky->sample(rng.uniform_double(), rng.uniform());
            const float cos_x = glm::dot(s.shading_normal, d.direction);
            if (d.pdf > 0.0f && cos_x > 0.0f) {
                const Color c = options_.sky->radiance(d.direction) * (cos_x / d.pdf);
                if (!is_black(c) && open_towards(s, d.direction, rays)) sum += c;
            }
        }
        return sum;
    }

    static Color unshadowed(const Color& intensity, const vec3& light, const SurfaceHit& s) {
        const vec3 w = light - s.position;
        const float d2 = glm::dot(w, w);
        const float cos_x = glm::dot(s.shading_normal, w) / std::sqrt(d2);
        return cos_x > 0.0f && d2 > 0.0f ? intensity * (cos_x / d2) : Color(0.0f);
    }

    bool visible(const SurfaceHit& s, const vec3& target, uint64_t& rays) const {
        ++rays;
        const RayTracer::Segment seg = tracer_.segment_to(s.position, s.geometric_normal, target);
        return !tracer_.occluded(seg.origin, seg.direction, seg.tfar);
    }

    // Whether nothing lies between s and infinity along unit direction d.
    bool open_towards(const SurfaceHit& s, const vec3& d, uint64_t& rays) const {
        ++rays;
        return !tracer_.occluded(tracer_.offset_origin(s.position, s.geometric_normal, d), d,
                                 std::numeric_limits<float>::infinity());
    }

    const RayTracer& tracer_;
    const Scene& scene_;
    const PathTracerOptions& options_;
    AreaLightSampler area_;
    std::vector<Vpl> punctual_;
};

}  // namespace

PathTracerResult render_path_traced(const RayTracer& tracer, const ImageCamera& camera,
                                    const PathTracerOptions& options, bool show_progress, const Ranks& ranks) {
    if (options.max_bounces < 0) throw Error("--max-bounces must be 0 or more");
    const PathTracer pt(tracer, options);
    const int w = camera.width();
    std::vector<uint32_t> every_pixel;
    if (!options.pixels) {
        every_pixel.resize(static_cast<size_t>(w) * camera.height());
        std::iota(every_pixel.begin(), every_pixel.end(), 0u);
    }
    const std::vector<uint32_t>& pixels = options.pixels ? *options.pixels : every_pixel;
    PathTracerResult result;
    result.sampling = make_pixel_sampling(tracer, camera, options.spp, options.edge_spp);
    result.radiance.assign(pixels.size(), dvec3(0.0));
    result.emission.assign(pixels.size(), Color(0.0f));
    // Runs of pixels dealt to ranks and threads: short enough to share a sparse reference's few
    // pixels among many cores.
    constexpr uint32_t kRun = 64;
    std::vector<uint32_t> run_first;
    for (size_t i = 0; i < pixels.size(); i += kRun) run_first.push_back(static_cast<uint32_t>(i));
    run_first.push_back(static_cast<uint32_t>(pixels.size()));
    const std::vector<size_t> runs = ranks.owned(run_first.size() - 1);
    std::vector<uint64_t> run_rays(runs.size(), 0);
    Progress progress("path tracing", show_progress ? pixels.size() : 0);
    tbb::parallel_for(size_t(0), runs.size(), [&](size_t k) {
        const size_t first = run_first[runs[k]], last = run_first[runs[k] + 1];
        for (size_t i = first; i < last; ++i) {
            const uint32_t pixel = pixels[i];
            const int x = static_cast<int>(pixel % w), y = static_cast<int>(pixel / w);
            Rng rng(hash_key(options.seed, 0x7a7e, pixel));
            const int paths = result.sampling.samples(pixel);
            dvec3 sum(0.0);
            for (const vec2& s : pixel_samples(paths, options.seed, pixel)) {
                Color seen;
                sum += pt.trace(camera.origin(x + s.x, y + s.y), camera.direction(x + s.x, y + s.y), rng, run_rays[k],
                                seen);
                result.emission[i] += seen / static_cast<float>(paths);
            }
            result.radiance[i] = sum / static_cast<double>(paths);
        }
        if (show_progress) progress.advance(last - first);
    });
    for (uint64_t r : run_rays) result.rays += r;
    result.rays = ranks.sum(result.rays);
    ranks.gather_ranges(result.radiance, run_first);
    ranks.gather_ranges(result.emission, run_first);
    return result;
}

}  // namespace mrcs
