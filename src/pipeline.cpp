#include "mrcs/pipeline.h"

#include "mrcs/bias_compensation.h"
#include "mrcs/gather.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"
#include "mrcs/npy.h"
#include "mrcs/overlay.h"
#include "mrcs/path_tracer.h"
#include "mrcs/random_lights.h"
#include "mrcs/threading.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

namespace mrcs {

const char* method_name(Method m) {
    switch (m) {
    case Method::Full: return "full";
    case Method::Mrcs: return "mrcs";
    case Method::Random: return "random";
    case Method::Path: return "path";
    }
    return "?";
}

namespace {

const char* phase1_name(Phase1Method m) {
    return m == Phase1Method::Farthest ? "farthest" : m == Phase1Method::Uniform ? "uniform" : "sampling";
}

}  // namespace

VplOptions RenderSettings::vpl_options() const {
    VplOptions o = vpl;
    o.seed = seed;
    for (int n : o.hemicube)
        if (n % 2 != 0) throw Error("--hemicube: resolution " + std::to_string(n) + " is odd; it must be even");
    return o;
}

MrcsOptions RenderSettings::mrcs_options() const {
    MrcsOptions o;
    o.rows.rows = rows;
    o.rows.estimator = row_estimator;
    o.rows.block_samples = block_samples;
    o.clustering.columns = columns;
    o.clustering.phase1 = phase1;
    o.clustering.phase1_method = phase1_method;
    o.seed = mrcs_seed >= 0 ? static_cast<uint64_t>(mrcs_seed) : seed;
    return o;
}

nlohmann::json RenderSettings::to_json() const {
    const bool index = !camera.empty() && camera.find_first_not_of("0123456789") == std::string::npos;
    nlohmann::json j = {{"method", method_name(method)},
                        {"camera", index ? nlohmann::json(std::stoll(camera)) : nlohmann::json(camera)},
                        {"spp", spp},
                        {"seed", seed}};
    if (has_sky()) {
        if (!env.empty()) j["env"] = env;
        else j["env-color"] = env_color;
        j["env-scale"] = env_scale;
    }
    if (method == Method::Path) {
        j["max-bounces"] = max_bounces;
        return j;
    }
    j["sun-grid"] = vpl.sun_grid;
    if (has_sky()) j.update({{"env-lights", vpl.env_lights}, {"env-grid", vpl.env_grid}});
    j.update({{"levels", vpl.levels},
              {"area-samples", vpl.area_samples},
              {"hemicube", vpl.hemicube},
              {"jitter", vpl.jitter},
              {"vpl-weights", vpl.weights == VplWeights::Seed ? "seed" : "formfactor"},
              {"vpl-sampling", vpl.sampling == VplSampling::Random ? "random" : "hemicube"},
              {"clamp-distance", clamp_distance},
              {"bias-compensation", bias_compensation}});
    if (method == Method::Full) return j;
    const MrcsOptions o = mrcs_options();
    j.update({{"columns", columns}, {"mrcs-seed", o.seed}});
    if (method == Method::Mrcs)
        j.update({{"rows", rows},
                  {"phase1", o.clustering.phase1_clusters()},
                  {"phase1-method", phase1_name(phase1_method)},
                  {"row-estimator", row_estimator == RowEstimator::Block ? "block" : "point"},
                  {"block-samples", block_samples == 0 ? nlohmann::json("all") : nlohmann::json(block_samples)}});
    return j;
}

std::unique_ptr<LoadedScene> load_scene(const std::string& path, double* load_seconds, double* bvh_seconds) {
    auto s = std::make_unique<LoadedScene>();
    Stopwatch load;
    std::vector<std::string> warnings;
    s->scene = load_gltf(path, &warnings);
    if (Ranks::world().root())  // every rank loads the scene; one says what is odd about it
        for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
    if (load_seconds) *load_seconds = load.seconds();
    Stopwatch bvh;
    s->tracer = std::make_unique<RayTracer>(s->scene);
    if (bvh_seconds) *bvh_seconds = bvh.seconds();
    s->diagonal = s->scene.bounds().diagonal();
    return s;
}

ImageCamera make_camera(const LoadedScene& s, const RenderSettings& settings) {
    const Camera& camera = select_camera(s.scene, settings.camera, settings.scene);
    glm::ivec2 size = s.scene.image_size.value_or(glm::ivec2(512, 512));
    if (settings.width > 0) size = glm::ivec2(settings.width, settings.height > 0 ? settings.height : settings.width);
    else if (settings.height > 0) size = glm::ivec2(settings.height, settings.height);
    return ImageCamera(camera, size.x, size.y);
}

std::shared_ptr<const Environment> load_sky(const RenderSettings& s) {
    if (!s.env.empty() && !s.env_color.empty()) throw Error("--env and --env-color exclude each other");
    const float scale = static_cast<float>(s.env_scale);
    if (!s.env.empty()) return std::make_shared<const Environment>(Environment::from_file(s.env, scale));
    if (s.env_color.empty()) return nullptr;
    if (s.env_color.size() != 3) throw Error("--env-color needs three values R,G,B");
    const Color c(static_cast<float>(s.env_color[0]), static_cast<float>(s.env_color[1]), static_cast<float>(s.env_color[2]));
    return std::make_shared<const Environment>(Environment::constant(c * scale));
}

void require_light(const Scene& scene, const Environment* sky, const std::string& path) {
    if (!scene.has_lights() && !sky)
        throw Error(path + ": the scene has no light (no emissive material, no KHR_lights_punctual light) and no "
                           "--env or --env-color sky is given");
}

nlohmann::json light_counts(const Scene& scene, const Environment* sky) {
    size_t spots = 0;
    for (const PunctualLight& l : scene.punctual_lights) spots += l.type == PunctualLight::Type::Spot;
    return {{"area", scene.area_lights.size()}, {"point", scene.punctual_lights.size() - spots}, {"spot", spots},
            {"directional", scene.directional_lights.size()}, {"env", sky ? 1 : 0}};
}

template <class T, class Make>
std::shared_ptr<const T> RenderCache::find_or_make(Entries<T>& entries, const std::string& key, const char* what,
                                                   std::vector<std::string>& reused, Make make) {
    for (auto it = entries.begin(); it != entries.end(); ++it)
        if (it->first == key) {
            entries.splice(entries.begin(), entries, it);  // most recently used first
            reused.push_back(what);
            return it->second;
        }
    std::shared_ptr<const T> value = make();
    entries.emplace_front(key, value);
    if (entries.size() > capacity_) entries.pop_back();
    return value;
}

namespace {

std::string scene_key(const RenderSettings& s) { return std::filesystem::absolute(s.scene).lexically_normal().string(); }

// Everything that makes the sky; empty without one.
std::string sky_key(const RenderSettings& s) {
    if (!s.has_sky()) return "";
    const std::string file = s.env.empty() ? "" : std::filesystem::absolute(s.env).lexically_normal().string();
    return nlohmann::json{file, s.env_color, s.env_scale}.dump();
}

}  // namespace

std::shared_ptr<const LoadedScene> RenderCache::scene(const RenderSettings& s, Timings& t,
                                                      std::vector<std::string>& reused) {
    return find_or_make(scenes_, scene_key(s), "scene", reused,
                        [&] { return std::shared_ptr<const LoadedScene>(load_scene(s.scene, &t.load, &t.bvh)); });
}

std::shared_ptr<const Environment> RenderCache::sky(const RenderSettings& s, std::vector<std::string>& reused) {
    if (!s.has_sky()) return nullptr;
    return find_or_make(skies_, sky_key(s), "sky", reused, [&] { return load_sky(s); });
}

std::shared_ptr<const VplSet> RenderCache::vpls(const LoadedScene& scene, const Environment* sky, const RenderSettings& s,
                                                Timings& t, std::vector<std::string>& reused) {
    const VplOptions o = s.vpl_options();
    const nlohmann::json key = {scene_key(s), o.levels, o.area_samples, o.hemicube, o.jitter, static_cast<int>(o.weights),
                                static_cast<int>(o.sampling), o.seed, o.sun_grid, sky_key(s), o.env_lights, o.env_grid};
    return find_or_make(vpls_, key.dump(), "vpls", reused, [&] {
        Stopwatch time;
        auto v = std::make_shared<const VplSet>(generate_vpls(*scene.tracer, o, sky));
        t.vpls = time.seconds();
        return v;
    });
}

std::shared_ptr<const GatherPoints> RenderCache::gather(const LoadedScene& scene, const Environment* sky,
                                                        const ImageCamera& camera, const RenderSettings& s, Timings& t,
                                                        std::vector<std::string>& reused) {
    const nlohmann::json key = {scene_key(s), s.camera, camera.width(), camera.height(), s.spp, s.seed, sky_key(s)};
    return find_or_make(gathers_, key.dump(), "gather_points", reused, [&] {
        Stopwatch time;
        auto g = std::make_shared<const GatherPoints>(make_gather_points(*scene.tracer, camera, s.spp, s.seed, sky));
        t.gather = time.seconds();
        return g;
    });
}

namespace {

std::string sibling(const std::string& path, const std::string& extension) {
    return std::filesystem::path(path).replace_extension(extension).string();
}

ImageLayer rgb_layer(const std::string& name, const std::vector<Color>& values) {
    ImageLayer layer{name, 3, {}};
    layer.data.reserve(3 * values.size());
    for (const Color& c : values)
        for (int k = 0; k < 3; ++k) layer.data.push_back(c[k]);
    return layer;
}

std::vector<ImageLayer> aov_layers(const GatherPoints& g) {
    ImageLayer depth{"depth", 1, {g.depth.begin(), g.depth.end()}};
    return {rgb_layer("albedo", g.albedo), rgb_layer("normal", g.normal), depth};
}

// Where the representatives lie: by the material of their surface, and by level.
nlohmann::json representative_summary(const Scene& scene, const std::vector<Vpl>& vpls, const MrcsResult& m) {
    std::map<std::string, int> by_material;
    std::vector<int> by_level;
    for (const Representative& r : m.representatives) {
        const Vpl& v = vpls[r.column];
        const std::string name = v.kind == Vpl::Kind::Directional ? "(sun)"
                                 : v.triangle == Vpl::kNoTriangle ? "(punctual light)"
                                                                  : scene.materials[scene.triangle_material[v.triangle]].name;
        ++by_material[name];
        if (by_level.size() <= v.level) by_level.resize(v.level + 1, 0);
        ++by_level[v.level];
    }
    return {{"per_material", by_material}, {"per_level", by_level}};
}

void write_mrcs_data(const RenderOutputs& out, const MrcsResult& m) {
    if (!out.rows_out.empty()) {
        const Eigen::MatrixXf& R = m.matrix.R;
        // R as (blocks x VPLs x RGB), the layout of A.
        const size_t blocks = static_cast<size_t>(R.rows() / 3), n = static_cast<size_t>(R.cols());
        write_npy(out.rows_out, {blocks, n, 3}, [&](const auto& sink) {
            std::vector<float> row(3 * n);
            for (size_t b = 0; b < blocks; ++b) {
                for (size_t j = 0; j < n; ++j)
                    for (int c = 0; c < 3; ++c) row[3 * j + c] = R(3 * b + c, j);
                sink(row.data(), row.size());
            }
        });
    }
    if (!out.clusters_out.empty()) {
        std::vector<int64_t> cluster_of(m.norms.size(), -1);
        for (size_t k = 0; k < m.clustering.clusters.size(); ++k)
            for (uint32_t j : m.clustering.clusters[k]) cluster_of[j] = static_cast<int64_t>(k);
        nlohmann::json reps = nlohmann::json::array();
        for (const Representative& r : m.representatives)
            reps.push_back({{"vpl", r.column}, {"cluster", cluster_of[r.column]}, {"scale", r.scale}});
        write_json(out.clusters_out, {{"cluster_of_vpl", cluster_of},
                                      {"representatives", reps},
                                      {"row_pixels", m.matrix.pixels},
                                      {"column_norms", m.norms}});
    }
}

// The reference a run is measured against: the image, and its emission layer unless emitters
// are included.
struct Reference {
    Image image;
    std::optional<Image> emission;
    const Image* mask() const { return emission ? &*emission : nullptr; }
};

Reference read_reference(const RenderOutputs& out, int width, int height) {
    Reference r{read_image(out.reference), std::nullopt};
    if (r.image.width != width || r.image.height != height)
        throw Error(out.reference + ": the reference is " + std::to_string(r.image.width) + "x" +
                    std::to_string(r.image.height) + ", the render " + std::to_string(width) + "x" +
                    std::to_string(height));
    if (!out.include_emitters) r.emission = read_image_layer(out.reference, "emission");
    return r;
}

// --bias-compensation (DESIGN.md section 3): adds to each pixel, in gather point order as render_full
// does, what the clamp removed from the light of `lights`, the VPLs the image was rendered with.
void add_bias_compensation(const LoadedScene& s, const GatherPoints& g, const std::vector<Vpl>& lights,
                           const RenderSettings& settings, float clamp, const Ranks& ranks,
                           std::vector<dvec3>& radiance, Timings& timings, ShadowRayCounts& rays) {
    Stopwatch time;
    const CompensationResult c = compensate_bias(*s.tracer, s.scene, g, lights,
                                                 CompensationOptions{clamp, settings.vpl.levels, settings.seed}, true, ranks);
    if (ranks.root())
        for (size_t i = 0; i < g.size(); ++i) radiance[g.pixel[i]] += c.value[i];
    timings.compensation = time.seconds();
    rays.compensation = c.rays;
}

// K independent MRCS estimates on the same VPLs (mrcs seeds S..S+K-1, the first already rendered
// as `first`), each against the reference.
// The image is the root's; the other ranks only help render.
nlohmann::json seed_study(const RenderOutputs& out, const LoadedScene& s, const std::vector<Vpl>& vpls,
                          const GatherPoints& g, float clamp, const MrcsOptions& options, const Image& first,
                          const Ranks& ranks) {
    Stopwatch time;
    Reference reference;
    if (out.reference.empty()) {
        const FullRenderResult full = render_full(*s.tracer, g, vpls, ShadingOptions{clamp}, true, ranks);
        if (ranks.root()) reference.image = to_image(g.width, g.height, full.radiance, &g.emission);
        if (!out.include_emitters) {
            reference.emission = Image(g.width, g.height);
            reference.emission->pixels = g.emission;
        }
    } else if (ranks.root()) {
        reference = read_reference(out, g.width, g.height);
    }
    std::vector<double> errors;
    if (ranks.root()) errors.push_back(compare_images(first, reference.image, reference.mask()).relative_rmse);
    std::vector<uint64_t> seeds{options.seed};
    for (int k = 1; k < out.seeds; ++k) {
        MrcsOptions o = options;
        o.seed = options.seed + static_cast<uint64_t>(k);
        const MrcsResult m = render_mrcs(*s.tracer, g, vpls, o, clamp, false, ranks);
        if (ranks.root())
            errors.push_back(compare_images(to_image(g.width, g.height, m.render.radiance, &g.emission),
                                            reference.image, reference.mask())
                                 .relative_rmse);
        seeds.push_back(o.seed);
    }
    if (!ranks.root()) return nullptr;
    double mean = 0.0, var = 0.0;
    for (double e : errors) mean += e / errors.size();
    for (double e : errors) var += (e - mean) * (e - mean) / std::max<size_t>(1, errors.size() - 1);
    std::printf("relative RMSE over %d MRCS seeds: %.4f +- %.4f\n", out.seeds, mean, std::sqrt(var));
    return {{"mrcs_seeds", seeds}, {"relative_rmse", errors}, {"mean", mean}, {"std", std::sqrt(var)},
            {"seconds", time.seconds()}};
}

}  // namespace

nlohmann::json run_render(const RenderSettings& settings, const RenderOutputs& out, RenderCache& cache,
                          const Ranks& ranks) {
    if (out.seeds > 1 && settings.method != Method::Mrcs) throw Error("--seeds needs --method mrcs");
    if (out.aovs && settings.method == Method::Path) throw Error("--aovs is not available with --method path");
    if (settings.bias_compensation && settings.method == Method::Path)
        throw Error("--bias-compensation needs --method full, mrcs or random: the path tracer does not clamp");
    if (settings.bias_compensation && out.seeds > 1)
        throw Error("--seeds does not take --bias-compensation: the seeds' estimates are measured without it");
    Stopwatch total;
    const Ranks::Traffic traffic_before = ranks.traffic();
    Timings timings;
    std::vector<std::string> reused;
    const std::shared_ptr<const LoadedScene> s = cache.scene(settings, timings, reused);
    const std::shared_ptr<const Environment> sky = cache.sky(settings, reused);
    require_light(s->scene, sky.get(), settings.scene);
    const ImageCamera camera = make_camera(*s, settings);
    const int width = camera.width(), height = camera.height();
    check_render_resources(s->scene, width, height, settings, out);  // before anything big is allocated
    ranks.agree();  // every rank has read the scene and the sky, or all stop here
    ShadowRayCounts rays;
    std::shared_ptr<const VplSet> vpls = std::make_shared<const VplSet>();
    Image image;
    std::vector<Color> emission;
    std::vector<ImageLayer> layers;
    std::vector<uint32_t> marked;  // representatives, for the overlay
    nlohmann::json report = {{"scene", settings.scene}, {"width", width}, {"height", height},
                             {"method", method_name(settings.method)}, {"parameters", settings.to_json()}};

    if (settings.method == Method::Path) {
        PathTracerOptions pt{settings.spp, settings.max_bounces, settings.seed, sky.get()};
        Stopwatch render;
        PathTracerResult r = render_path_traced(*s->tracer, camera, pt, true, ranks);
        timings.columns = render.seconds();
        rays.columns = r.rays;
        if (ranks.root()) image = to_image(width, height, r.radiance);
        emission = std::move(r.emission);
    } else {
        vpls = cache.vpls(*s, sky.get(), settings, timings, reused);
        const std::shared_ptr<const GatherPoints> gp = cache.gather(*s, sky.get(), camera, settings, timings, reused);
        const GatherPoints& g = *gp;
        const float clamp = static_cast<float>(settings.clamp_distance * s->diagonal);
        emission = g.emission;
        if (out.aovs) layers = aov_layers(g);
        if (settings.method == Method::Full || settings.method == Method::Random) {
            // Every VPL, or the random baseline's scaled draw of them (its sampling timed as its clustering).
            std::vector<Vpl> drawn;
            if (settings.method == Method::Random) {
                Stopwatch sampling;
                drawn = sample_random_vpls(vpls->vpls, settings.columns, settings.mrcs_options().seed,
                                           scene_radius(s->scene));
                timings.clustering = sampling.seconds();
                report["random"] = {{"distinct_vpls", drawn.size()}};
            }
            const std::vector<Vpl>& columns = settings.method == Method::Random ? drawn : vpls->vpls;
            Stopwatch render;
            FullRenderResult r = render_full(*s->tracer, g, columns, ShadingOptions{clamp}, true, ranks);
            timings.columns = render.seconds();
            rays.columns = r.shadow_rays;
            if (settings.bias_compensation)
                add_bias_compensation(*s, g, columns, settings, clamp, ranks, r.radiance, timings, rays);
            if (ranks.root()) image = to_image(width, height, r.radiance, &g.emission);
        } else {
            const MrcsOptions options = settings.mrcs_options();
            MrcsResult m = render_mrcs(*s->tracer, g, vpls->vpls, options, clamp, true, ranks);
            timings.rows = m.rows_seconds;
            timings.clustering = m.clustering_seconds;
            timings.columns = m.columns_seconds;
            rays.rows = m.matrix.shadow_rays;
            rays.columns = m.render.shadow_rays;
            if (settings.bias_compensation)
                add_bias_compensation(*s, g, m.scaled_vpls, settings, clamp, ranks, m.render.radiance, timings, rays);
            if (ranks.root()) image = to_image(width, height, m.render.radiance, &g.emission);
            for (const Representative& r : m.representatives) marked.push_back(r.column);
            report["mrcs"] = {{"rows", m.matrix.pixels.size()},
                              {"columns", m.representatives.size()},
                              {"clusters", {{"phase1", m.clustering.phase1_clusters},
                                            {"phase2", m.clustering.phase2_clusters},
                                            {"total", m.clustering.clusters.size()}}},
                              {"dropped_columns", m.clustering.dropped_columns},
                              {"row_pixels_per_block", m.matrix.pixels.empty() ? 0 : m.matrix.pixels[0].size()},
                              {"representatives", representative_summary(s->scene, vpls->vpls, m)}};
            if (ranks.root()) write_mrcs_data(out, m);
            if (out.seeds > 1)
                report["seeds"] = seed_study(out, *s, vpls->vpls, g, clamp, options, image, ranks);
        }
    }
    // What the ranks spent passing work and results (the last collective of the run).
    const Ranks::Traffic traffic = ranks.traffic();
    report["ranks"] = ranks.size();
    report["communication"] = {{"seconds", ranks.max(traffic.seconds - traffic_before.seconds)},
                               {"bytes_sent", ranks.sum(traffic.bytes_sent - traffic_before.bytes_sent)}};
    if (!ranks.root()) return report;  // the root writes every output
    if (!image.all_finite()) throw Error("internal: the image has NaN or infinite pixels; nothing written");
    if (!out.reference.empty() && out.seeds < 2) {
        const Reference reference = read_reference(out, width, height);
        report["error"] = to_json(compare_images(image, reference.image, reference.mask()));
        report["error"]["reference"] = out.reference;
        report["error"]["emitters_excluded"] = reference.emission.has_value();
    }

    layers.insert(layers.begin(), rgb_layer("emission", emission));
    write_exr(out.exr, image, layers);
    const std::string png = out.png.empty() ? sibling(out.exr, ".png") : out.png;
    write_preview_png(png, image, out.exposure);
    if (!out.overlay.empty())
        write_png(out.overlay, width, height, draw_vpl_overlay(image, out.exposure, camera, vpls->vpls, marked));
    timings.total = total.seconds();

    report["threads"] = active_threads();
    report.update(platform_json(s->tracer->embree()));
    report["seed"] = settings.seed;
    report["lights"] = light_counts(s->scene, sky.get());
    report["vpls"] = vpls->vpls.size();
    report["vpls_per_level"] = vpls->per_level;
    report["shadow_rays"] = rays.to_json();
    report["timings"] = timings.to_json();
    report["reused"] = reused;
    report["mrays_per_s"] = mrays_per_second(rays, timings);
    const dvec3 mean = image.mean();
    report["mean_radiance"] = {mean.x, mean.y, mean.z};
    report["outputs"] = {{"exr", out.exr}, {"png", png}};
    if (!out.overlay.empty()) report["outputs"]["overlay"] = out.overlay;
    const std::string report_path = out.report.empty() ? sibling(out.exr, ".json") : out.report;
    report["outputs"]["report"] = report_path;
    report.update(out.extra_report);
    write_json(report_path, report);  // last: a report on disk means every other output is complete
    return report;
}

}  // namespace mrcs
