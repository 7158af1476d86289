#include "mrcs/vpl.h"

#include "mrcs/hemicube.h"
#include "mrcs/rng.h"
#include "mrcs/sampling.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace mrcs {

namespace {

// Level-0 cosine VPLs over one area light, stratified by area: sample k takes the k-th stratum
// of the light's area CDF, so every triangle gets its share.
void sample_area_light(const Scene& scene, const AreaLight& light, int count, Rng& rng, std::vector<Vpl>& out) {
    std::vector<double> cdf(light.triangles.size());
    double total = 0.0;
    for (size_t i = 0; i < light.triangles.size(); ++i) cdf[i] = total += scene.triangle_area(light.triangles[i]);
    const float flux_per_radiance = kPi * light.area / count;
    for (int k = 0; k < count; ++k) {
        const double u = (k + rng.uniform_double()) / count * total;
        const size_t i = std::min<size_t>(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), cdf.size() - 1);
        const double lo = i == 0 ? 0.0 : cdf[i - 1];
        const float u1 = static_cast<float>(glm::clamp((u - lo) / (cdf[i] - lo), 0.0, 1.0));
        const uint32_t t = light.triangles[i];
        const vec2 b = sample_triangle(u1, rng.uniform());
        if (scene.cut_out(t, b.x, b.y)) continue;  // holes do not emit: the light's flux shrinks with its area
        const glm::uvec3& v = scene.triangles[t];
        Vpl vpl;
        vpl.position = (1 - b.x - b.y) * scene.positions[v.x] + b.x * scene.positions[v.y] + b.y * scene.positions[v.z];
        vpl.normal = scene.triangle_normal(t);
        vpl.flux = scene.emitted(t, b.x, b.y) * flux_per_radiance;  // Le where the sample lies (an emissive texture's)
        vpl.kind = Vpl::Kind::Cosine;
        vpl.level = 0;
        vpl.triangle = t;
        out.push_back(vpl);
    }
}

struct ShotRay {
    vec3 direction;  // unit, world space
    float weight;    // share of the source's flux before albedo (formfactor, random) or the report's seed weight
};

class Shooter {
public:
    Shooter(const RayTracer& tracer, const VplOptions& options)
        : tracer_(tracer), options_(options), radius_(scene_radius(tracer.scene())) {
        const Bounds b = tracer.scene().bounds();
        centre_ = 0.5f * (b.lower + b.upper);
        for (int n : options.hemicube) {
            hemicubes_.emplace_back(n, make_hemicube(n));
            cubes_.emplace_back(n, make_cube(n));
        }
    }

    // Every VPL deposited by one source, in texel order.
    std::vector<Vpl> shoot(const Vpl& source, int resolution, uint64_t key) const {
        Rng rng(key);
        const bool isotropic = is_isotropic(source.kind);
        const bool glossy = source.kind == Vpl::Kind::Glossy;
        std::vector<ShotRay> rays = options_.sampling == VplSampling::Random
                                        ? random_rays(source, resolution, isotropic, rng)
                                        : grid_rays(source, resolution, isotropic, key, rng);
        const vec3 origin = isotropic ? source.position : source.position + tracer_.epsilon() * source.normal;
        std::vector<Vpl> out;
        for (const ShotRay& r : rays) {
            // A glossy source's texel sends its flux x pi f(w_in, w) x the texel's share, the
            // cosine being in the share: the emitted distribution, which is f cos.
            const Color sent = glossy ? source.flux * (kPi * source.brdf.eval(source.normal, r.direction, source.incident))
                                      : source.flux;
            if (is_black(sent)) continue;
            const Hit hit = tracer_.intersect(origin, r.direction);
            if (!hit.valid) continue;
            const SurfaceHit s = tracer_.scene().surface_at(hit.triangle, hit.u, hit.v, r.direction);
            float share = r.weight;
            if (isotropic) share *= source.kind == Vpl::Kind::Spot ? source.spot_falloff(r.direction) : 1.0f;
            if (options_.weights == VplWeights::Seed && options_.sampling == VplSampling::Hemicube) {
                const float cos_o = isotropic ? 1.0f : glm::max(0.0f, glm::dot(source.normal, r.direction));
                const float cos_i = glm::max(0.0f, glm::dot(s.shading_normal, -r.direction));
                const float dist = glm::length(s.position - source.position);
                share *= cos_o * cos_i / (dist * dist);
            }
            deposit(s, sent, share, source.level, -r.direction, out);
        }
        return out;
    }

    // A sun's orthographic ray grid: G x G parallel rays over the square of side 2R perpendicular
    // to the light, centred on the scene, starting outside its bounding sphere; each ray carries the
    // irradiance over its cell, E (2R/G)^2. Cell centres, or a uniform point of each cell (jitter).
    std::vector<Vpl> shoot_parallel(const Vpl& sun, int grid, bool jitter, uint64_t key) const {
        Rng rng(key);
        const Frame frame(sun.normal);
        const float cell = 2.0f * radius_ / grid;
        std::vector<Vpl> out;
        for (int j = 0; j < grid; ++j)
            for (int i = 0; i < grid; ++i) {
                const float a = -radius_ + (i + (jitter ? rng.uniform() : 0.5f)) * cell;
                const float b = -radius_ + (j + (jitter ? rng.uniform() : 0.5f)) * cell;
                const vec3 origin = centre_ + a * frame.t + b * frame.b - 2.0f * radius_ * sun.normal;
                const Hit hit = tracer_.intersect(origin, sun.normal);
                if (!hit.valid) continue;
                deposit(tracer_.scene().surface_at(hit.triangle, hit.u, hit.v, sun.normal), sun.flux, cell * cell, sun.level,
                        -sun.normal, out);
            }
        return out;
    }

private:
    // The VPL a ray leaves on the surface it hits, facing the ray's origin, `incident` pointing back
    // along the ray: on a Lambertian surface a cosine VPL of the arriving flux times the albedo
    // there times the ray's share; on a glossy one, by --vpl-emission, a glossy VPL of the arriving
    // flux times the share (its BRDF reflects it), or a cosine VPL of that times the surface's
    // directional albedo for the incident direction. Nothing where the surface reflects nothing.
    void deposit(const SurfaceHit& s, const Color& arriving, float share, uint8_t source_level, const vec3& incident,
                 std::vector<Vpl>& out) const {
        Vpl vpl;
        vpl.position = s.position;
        vpl.normal = s.shading_normal;
        vpl.kind = Vpl::Kind::Cosine;
        vpl.level = static_cast<uint8_t>(source_level + 1);
        vpl.triangle = s.triangle;
        if (s.brdf.is_lambertian()) {
            if (is_black(s.albedo)) return;
            vpl.flux = arriving * s.albedo * share;
        } else {
            const Color albedo = s.brdf.albedo(s.shading_normal, incident);
            if (is_black(albedo)) return;
            if (options_.emission == VplEmission::Diffuse) {
                vpl.flux = arriving * albedo * share;
            } else {
                vpl.kind = Vpl::Kind::Glossy;
                vpl.flux = arriving * share;
                vpl.incident = incident;
                vpl.brdf = s.brdf;
            }
        }
        if (!is_black(vpl.flux)) out.push_back(vpl);
    }

    const std::vector<CubeTexel>& texels(int resolution, bool isotropic) const {
        auto& cache = isotropic ? cubes_ : hemicubes_;
        for (const auto& [n, t] : cache)
            if (n == resolution) return t;
        throw Error("internal: hemicube " + std::to_string(resolution) + " was not prepared");
    }

    // The ray grid's orientation, from a stream of the source's own (docs/DESIGN.md section 17): a
    // uniform turn about the normal (a hemicube), or a uniform rotation of the whole cube (an
    // isotropic light), so that over seeds the texels' directions cover every azimuth; the texel
    // layout, and with it the form factors, is kept.
    static Frame grid_frame(const Vpl& source, bool isotropic, uint64_t key) {
        Rng rng(hash_key(key, 0x0a1e47));
        const float u1 = rng.uniform(), u2 = rng.uniform();
        Frame frame(isotropic ? sample_uniform_sphere(u1, u2) : source.normal);
        const float phi = 2.0f * kPi * rng.uniform(), c = std::cos(phi), s = std::sin(phi);
        const vec3 t = c * frame.t + s * frame.b;
        frame.b = c * frame.b - s * frame.t;
        frame.t = t;
        return frame;
    }

    std::vector<ShotRay> grid_rays(const Vpl& source, int resolution, bool isotropic, uint64_t key, Rng& rng) const {
        const std::vector<CubeTexel>& grid = texels(resolution, isotropic);
        const Frame frame = grid_frame(source, isotropic, key);
        double seed_sum = 0.0;
        for (const CubeTexel& t : grid) seed_sum += t.distance_weight;
        std::vector<ShotRay> rays(grid.size());
        for (size_t i = 0; i < grid.size(); ++i) {
            const CubeTexel& t = grid[i];
            vec3 local = t.centre;
            if (options_.jitter) local += (2.0f * rng.uniform() - 1.0f) * t.half_u + (2.0f * rng.uniform() - 1.0f) * t.half_v;
            local = glm::normalize(local);
            rays[i].direction = glm::normalize(frame.to_world(local));
            rays[i].weight = options_.weights == VplWeights::FormFactor
                                 ? t.form_factor
                                 : static_cast<float>(t.distance_weight / seed_sum);
        }
        return rays;
    }

    // 3n^2 (cosine) or 6n^2 (isotropic) stratified random directions on an n x 3n or 2n x 3n grid.
    std::vector<ShotRay> random_rays(const Vpl& source, int resolution, bool isotropic, Rng& rng) const {
        const int nu = isotropic ? 2 * resolution : resolution, nv = 3 * resolution;
        const Frame frame(source.normal);
        const float weight = 1.0f / static_cast<float>(nu * nv);
        std::vector<ShotRay> rays;
        rays.reserve(static_cast<size_t>(nu) * nv);
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                const float u1 = (i + rng.uniform()) / nu, u2 = (j + rng.uniform()) / nv;
                const vec3 d = isotropic ? sample_uniform_sphere(u1, u2)
                                         : glm::normalize(frame.to_world(sample_cosine_hemisphere(u1, u2)));
                rays.push_back({d, weight});
            }
        return rays;
    }

    const RayTracer& tracer_;
    const VplOptions& options_;
    float radius_;
    vec3 centre_;
    std::vector<std::pair<int, std::vector<CubeTexel>>> hemicubes_, cubes_;
};

}  // namespace

Vpl punctual_vpl(const PunctualLight& light) {
    Vpl vpl;
    vpl.position = light.position;
    vpl.flux = light.intensity * (4.0f * kPi);
    if (light.type == PunctualLight::Type::Spot) {
        vpl.kind = Vpl::Kind::Spot;
        vpl.normal = light.direction;
        vpl.cos_outer = light.cos_outer;
        vpl.cos_inner = light.cos_inner;
    } else {
        vpl.kind = Vpl::Kind::Point;
    }
    return vpl;
}

Vpl directional_vpl(const DirectionalLight& light) {
    Vpl vpl;
    vpl.kind = Vpl::Kind::Directional;
    vpl.normal = light.direction;
    vpl.flux = light.irradiance;
    return vpl;
}

float scene_radius(const Scene& scene) { return 0.5f * scene.bounds().diagonal(); }

Color emitted_power(const Vpl& vpl, float scene_radius) {
    if (vpl.kind == Vpl::Kind::Directional) return vpl.flux * (kPi * scene_radius * scene_radius);
    if (vpl.kind == Vpl::Kind::Glossy) return vpl.flux * vpl.brdf.albedo(vpl.normal, vpl.incident);
    return vpl.flux;
}

VplSet generate_vpls(const RayTracer& tracer, const VplOptions& options, const Environment* sky) {
    if (options.levels < 0) throw Error("--levels must be 0 or more");
    if (options.area_samples < 1) throw Error("--area-samples must be at least 1");
    if (options.hemicube.empty()) throw Error("--hemicube needs at least one resolution");
    if (options.sun_grid < 1 || options.env_grid < 1) throw Error("--sun-grid and --env-grid must be at least 1");
    const Scene& scene = tracer.scene();
    VplSet set;
    Rng rng(hash_key(options.seed, 0));
    for (const AreaLight& light : scene.area_lights) sample_area_light(scene, light, options.area_samples, rng, set.vpls);
    for (const PunctualLight& light : scene.punctual_lights) set.vpls.push_back(punctual_vpl(light));
    for (const DirectionalLight& light : scene.directional_lights) set.vpls.push_back(directional_vpl(light));
    const size_t first_sky_sun = set.vpls.size();
    if (sky)
        for (const DirectionalLight& sun : sample_sky_suns(*sky, options.env_lights, options.seed))
            set.vpls.push_back(directional_vpl(sun));
    set.per_level.push_back(set.vpls.size());

    const Shooter shooter(tracer, options);
    size_t level_begin = 0;
    for (int level = 0; level < options.levels; ++level) {
        const size_t level_end = set.vpls.size();
        const int resolution = options.resolution_for_source_level(level);
        // Only level 0 has suns: a glTF sun's grid, or a sky sun's (always jittered).
        auto sun_grid = [&](size_t i) { return i >= first_sky_sun ? options.env_grid : options.sun_grid; };
        std::vector<std::vector<Vpl>> shot(level_end - level_begin);
        tbb::parallel_for(size_t(0), shot.size(), [&](size_t i) {
            const Vpl& source = set.vpls[level_begin + i];
            const uint64_t key = hash_key(options.seed, level + 1, i);
            shot[i] = source.kind == Vpl::Kind::Directional
                          ? shooter.shoot_parallel(source, sun_grid(i), i >= first_sky_sun || options.jitter, key)
                          : shooter.shoot(source, resolution, key);
        });
        for (size_t i = 0; i < shot.size(); ++i) {
            const Vpl::Kind kind = set.vpls[level_begin + i].kind;
            if (kind == Vpl::Kind::Directional)
                set.rays += static_cast<uint64_t>(sun_grid(i)) * sun_grid(i);
            else
                set.rays += static_cast<uint64_t>(is_isotropic(kind) ? 6 : 3) * resolution * resolution;
        }
        size_t count = 0;
        for (auto& s : shot) {
            count += s.size();
            set.vpls.insert(set.vpls.end(), s.begin(), s.end());
        }
        set.per_level.push_back(count);
        level_begin = level_end;
    }
    return set;
}

}  // namespace mrcs
