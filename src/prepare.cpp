#include "mrcs/prepare.h"

#include "mrcs/gltf_loader.h"
#include "mrcs/log.h"
#include "mrcs/settings.h"

#include <filesystem>

namespace mrcs {

std::unique_ptr<LoadedScene> load_scene(const std::string& path, MaterialModel materials, double* load_seconds,
                                        double* bvh_seconds) {
    auto s = std::make_unique<LoadedScene>();
    Stopwatch load;
    std::vector<std::string> warnings;
    s->scene = load_gltf(path, &warnings);
    s->scene.material_model = materials;
    if (Ranks::world().root())  // every rank loads the scene; one says what is odd about it
        for (const std::string& w : warnings) log_warning(w);
    if (load_seconds) *load_seconds = load.seconds();
    Stopwatch bvh;
    s->tracer = std::make_unique<RayTracer>(s->scene);
    if (bvh_seconds) *bvh_seconds = bvh.seconds();
    s->diagonal = s->scene.bounds().diagonal();
    return s;
}

glm::ivec2 image_size(const RenderSettings& settings, const std::optional<glm::ivec2>& scene_size) {
    if (settings.width > 0) return glm::ivec2(settings.width, settings.height > 0 ? settings.height : settings.width);
    if (settings.height > 0) return glm::ivec2(settings.height, settings.height);
    return scene_size.value_or(glm::ivec2(512, 512));
}

ImageCamera make_camera(const LoadedScene& s, const RenderSettings& settings) {
    const std::optional<Camera> look_at = parse_look_at(settings.camera);
    const Camera& camera = look_at ? *look_at : select_camera(s.scene, settings.camera, settings.scene);
    const glm::ivec2 size = image_size(settings, s.scene.image_size);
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

std::string gather_key(const RenderSettings& s, const ImageCamera& camera) {
    RenderSettings resolved = s;  // --width 0 and the scene's own size, when they agree, are one
    resolved.width = camera.width();
    resolved.height = camera.height();
    return cache_key(resolved, kGatherKey);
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

std::shared_ptr<const LoadedScene> RenderCache::scene(const RenderSettings& s, Timings& t,
                                                      std::vector<std::string>& reused) {
    return find_or_make(scenes_, cache_key(s, kSceneKey), "scene", reused,
                        [&] { return std::shared_ptr<const LoadedScene>(load_scene(s.scene, s.materials, &t.load, &t.bvh)); });
}

std::shared_ptr<const Environment> RenderCache::sky(const RenderSettings& s, std::vector<std::string>& reused) {
    if (!s.has_sky()) return nullptr;
    return find_or_make(skies_, cache_key(s, kSkyKey), "sky", reused, [&] { return load_sky(s); });
}

std::shared_ptr<const VplSet> RenderCache::vpls(const LoadedScene& scene, const Environment* sky, const RenderSettings& s,
                                                Timings& t, std::vector<std::string>& reused) {
    const VplOptions o = s.vpl_options();
    return find_or_make(vpls_, cache_key(s, kVplKey), "vpls", reused, [&] {
        Stopwatch time;
        auto v = std::make_shared<const VplSet>(generate_vpls(*scene.tracer, o, sky));
        t.vpls = time.seconds();
        return v;
    });
}

std::shared_ptr<const GatherPoints> RenderCache::gather(const LoadedScene& scene, const Environment* sky,
                                                        const ImageCamera& camera, const RenderSettings& s, Timings& t,
                                                        std::vector<std::string>& reused) {
    return find_or_make(gathers_, gather_key(s, camera), "gather_points", reused, [&] {
        Stopwatch time;
        auto g = std::make_shared<const GatherPoints>(
            make_gather_points(*scene.tracer, camera, s.spp, s.seed, sky, s.edge_spp));
        t.gather = time.seconds();
        return g;
    });
}

PreparedInput prepare(const RenderSettings& settings, bool vpls, const ResourceCheck& check, RenderCache& cache,
                      const Ranks& ranks) {
    check_pixel_sampling(settings.spp, settings.edge_spp);  // before the scene is read
    Timings timings;
    std::vector<std::string> reused;
    std::shared_ptr<const LoadedScene> scene = cache.scene(settings, timings, reused);
    std::shared_ptr<const Environment> sky = cache.sky(settings, reused);
    require_light(scene->scene, sky.get(), settings.scene);
    PreparedInput in{settings, scene, sky, make_camera(*scene, settings), std::make_shared<const VplSet>(), nullptr,
                     static_cast<float>(settings.clamp_distance * scene->diagonal), ranks, timings, reused, {}, {}};
    check(scene->scene, in.camera);  // before anything big is allocated
    ranks.agree();  // every rank has read the scene and the sky, or all stop here
    if (vpls) {
        in.vpl_key = cache_key(settings, kVplKey);
        in.gather_key = gather_key(settings, in.camera);
        in.vpls = cache.vpls(*scene, sky.get(), settings, in.timings, in.reused);
        in.gather = cache.gather(*scene, sky.get(), in.camera, settings, in.timings, in.reused);
    }
    return in;
}

}  // namespace mrcs
