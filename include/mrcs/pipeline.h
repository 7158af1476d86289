// The render pipeline every front end shares (the CLI's render, batch studies, benchmarks):
// scene -> BVH -> VPLs -> gather points -> method -> image, report and files.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/mrcs.h"
#include "mrcs/report.h"
#include "mrcs/resource_guard.h"
#include "mrcs/vpl.h"

#include <nlohmann/json.hpp>

#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mrcs {

enum class Method { Full, Mrcs, Random, Path };
const char* method_name(Method m);

// Every choice that shapes a render's image, as the render command's flags give it.
struct RenderSettings {
    std::string scene;
    int width = 0, height = 0;  // 0: the scene's extras.image_size, else 512 (height 0: as width)
    std::string camera = "0";  // an index in the order of the camera nodes, or a name
    int spp = 1;
    uint64_t seed = 1;

    VplOptions vpl;                // its seed is `seed`
    double clamp_distance = 0.02;  // fraction of the scene's bounding-box diagonal
    bool bias_compensation = false;  // add back what the clamp removes (not with --method path)

    // The sky (DESIGN.md section 8): a lat-long EXR or HDR file, or a constant colour; neither: none.
    std::string env;
    std::vector<double> env_color;  // R, G, B
    double env_scale = 1.0;
    bool has_sky() const { return !env.empty() || !env_color.empty(); }

    Method method = Method::Full;
    int rows = 300, columns = 900, phase1 = -1;  // phase1 -1: round(2c/3)
    Phase1Method phase1_method = Phase1Method::Sampling;
    RowEstimator row_estimator = RowEstimator::Point;
    int block_samples = 4;   // 0: every pixel of the block
    int64_t mrcs_seed = -1;  // -1: `seed`
    int max_bounces = 1;     // --method path
    ResourceLimits limits;   // never changes the image: not in to_json()

    VplOptions vpl_options() const;
    MrcsOptions mrcs_options() const;
    // The parameters under their flag names (`area-samples`, `row-estimator`, ...), resolved.
    nlohmann::json to_json() const;
};

// A scene ready to render: loaded and its BVH built.
struct LoadedScene {
    Scene scene;
    std::unique_ptr<RayTracer> tracer;
    float diagonal = 0.0f;
};

// Loads a glTF scene and builds its BVH; warnings go to stderr.
std::unique_ptr<LoadedScene> load_scene(const std::string& path, double* load_seconds, double* bvh_seconds);
// The camera of the settings, over the settings' image size.
ImageCamera make_camera(const LoadedScene& scene, const RenderSettings& settings);
// The settings' sky, scaled by --env-scale; null without one.
std::shared_ptr<const Environment> load_sky(const RenderSettings& settings);
// Throws unless the scene or the sky gives some light.
void require_light(const Scene& scene, const Environment* sky, const std::string& path);
// How many lights of each kind light the scene: {area, point, spot, directional, env}.
nlohmann::json light_counts(const Scene& scene, const Environment* sky);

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

// Where a render's files go and what extras it computes.
struct RenderOutputs {
    std::string exr = "render.exr";
    std::string png, report;  // default: the EXR's name with .png / .json
    std::string overlay, rows_out, clusters_out;
    float exposure = 0.0f;
    bool aovs = false;
    std::string reference;  // an EXR to measure the image against (DESIGN.md section 5)
    bool include_emitters = false;
    int seeds = 1;          // --method mrcs: K estimates on the same VPLs, each against the reference
    nlohmann::json extra_report = nlohmann::json::object();  // merged into the report (a study's run)
};

// Renders, writes every output atomically and returns the report as written (DESIGN.md section 7).
// Throws Error on bad input. Every rank calls it alike: they share the work, the root writes the
// files and returns the whole report (the others return theirs, unwritten and partial).
nlohmann::json run_render(const RenderSettings& settings, const RenderOutputs& outputs, RenderCache& cache,
                          const Ranks& ranks = Ranks::world());

}  // namespace mrcs
