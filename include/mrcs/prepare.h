// What every method renders from, made by one step that `render`, `batch`, `bench` and `matrix`
// share (docs/DESIGN.md section 12): the scene and its BVH, the sky, the camera, the VPL set, the gather
// points, the clamp radius and the ranks.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/environment.h"
#include "mrcs/gather.h"
#include "mrcs/ranks.h"
#include "mrcs/ray_tracer.h"
#include "mrcs/render_settings.h"
#include "mrcs/report.h"
#include "mrcs/scene.h"
#include "mrcs/vpl.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// A scene ready to render: loaded and its BVH built.
struct LoadedScene {
    Scene scene;
    std::unique_ptr<RayTracer> tracer;
    float diagonal = 0.0f;
};

// Loads a glTF scene, to be read with that material model, and builds its BVH; its warnings go to the log (log.h).
std::unique_ptr<LoadedScene> load_scene(const std::string& path, MaterialModel materials, double* load_seconds,
                                        double* bvh_seconds);
// The image size of the settings (--width, --height), else the scene's extras.image_size, else 512.
glm::ivec2 image_size(const RenderSettings& settings, const std::optional<glm::ivec2>& scene_size);
// The camera of the settings, over the settings' image size.
ImageCamera make_camera(const LoadedScene& scene, const RenderSettings& settings);
// The settings' sky, scaled by --env-scale; null without one.
std::shared_ptr<const Environment> load_sky(const RenderSettings& settings);
// Throws unless the scene or the sky gives some light.
void require_light(const Scene& scene, const Environment* sky, const std::string& path);
// How many lights of each kind light the scene: {area, point, spot, directional, env}.
nlohmann::json light_counts(const Scene& scene, const Environment* sky);

// The cache key of the gather points of a render (settings.h's cache_key), its size as the camera has it.
std::string gather_key(const RenderSettings& settings, const ImageCamera& camera);

// What runs of one process share: scenes with their BVHs, VPL sets and gather points, keyed by
// the settings that make them, so a study loads, builds and shoots each only once. Holds the
// most recently used few of each.
class RenderCache {
public:
    explicit RenderCache(size_t capacity = 3) : capacity_(capacity) {}
    std::shared_ptr<const LoadedScene> scene(const RenderSettings& s, Timings& t, std::vector<std::string>& reused);
    // Null without a sky.
    std::shared_ptr<const Environment> sky(const RenderSettings& s, std::vector<std::string>& reused);
    std::shared_ptr<const VplSet> vpls(const LoadedScene& scene, const Environment* sky, const RenderSettings& s,
                                       Timings& t, std::vector<std::string>& reused);
    std::shared_ptr<const GatherPoints> gather(const LoadedScene& scene, const Environment* sky, const ImageCamera& camera,
                                               const RenderSettings& s, Timings& t, std::vector<std::string>& reused);

private:
    template <class T>
    using Entries = std::list<std::pair<std::string, std::shared_ptr<const T>>>;
    template <class T, class Make>
    std::shared_ptr<const T> find_or_make(Entries<T>& entries, const std::string& key, const char* what,
                                          std::vector<std::string>& reused, Make make);
    size_t capacity_;
    Entries<LoadedScene> scenes_;
    Entries<Environment> skies_;
    Entries<VplSet> vpls_;
    Entries<GatherPoints> gathers_;
};

// A render's input, ready for its method.
struct PreparedInput {
    RenderSettings settings;
    std::shared_ptr<const LoadedScene> scene;
    std::shared_ptr<const Environment> sky;      // null without one
    ImageCamera camera;
    std::shared_ptr<const VplSet> vpls;          // empty unless the VPLs were asked for
    std::shared_ptr<const GatherPoints> gather;  // null unless the VPLs were asked for
    float clamp = 0.0f;                          // the clamp radius: --clamp-distance x the scene's diagonal
    const Ranks& ranks;
    Timings timings;                   // load, bvh, vpls, gather
    std::vector<std::string> reused;   // what came from the cache: "scene", "sky", "vpls", "gather_points"
    std::string vpl_key, gather_key;   // their cache keys (settings.h's cache_key), with the VPLs asked for

    int width() const { return camera.width(); }
    int height() const { return camera.height(); }
};

// The resource guard of a run (resource_guard.h), given the scene and the camera: called before
// anything big is allocated or any VPL is shot.
using ResourceCheck = std::function<void(const Scene& scene, const ImageCamera& camera)>;

// Loads (or takes from the cache) the scene and the sky, makes the camera, runs the check, and
// with `vpls` shoots the VPL set and traces the gather points. Every rank calls it alike: they
// agree that all have read the scene and the sky before anything is shot.
PreparedInput prepare(const RenderSettings& settings, bool vpls, const ResourceCheck& check, RenderCache& cache,
                      const Ranks& ranks);

}  // namespace mrcs
