// A rendering method (docs/DESIGN.md section 12): `full`, `mrcs`, `random`, `path`, ... Each is one
// header/source pair under methods/ and one line of the registry (method_registry.cpp), which the
// command line, studies, the benchmark, --help and the resource guard read; nothing else knows the
// methods by name.
//
// A method owns:
// - its name (`--method NAME`), a one-line summary for --help, and what it renders from
//   (MethodInput: the VPL set with gather points, or camera rays alone);
// - its flags (MethodFlag: name, default, check, help text), which it reads from the text the
//   render was given (method_flags.h): adding a method adds no field to RenderSettings and no case
//   anywhere else; a flag it does not list, or a shared setting it does not read (settings.h), is
//   refused when given; its own output files are its flags too (MRCS's --rows-out, Lightcuts'
//   --cut-map), and what it hands back beyond the image goes by name in MethodResult::extras;
// - its parameters in the report and in a study's rows (Method::parameters), its share of the
//   memory estimate (Method::add_memory), and its run: prepared input -> image, with its own part
//   of the report, its ray counts and its timings (Method::render).
#pragma once

#include "mrcs/image.h"
#include "mrcs/prepare.h"
#include "mrcs/render_settings.h"
#include "mrcs/report.h"
#include "mrcs/resource_guard.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mrcs {

// What a method renders from, made by prepare() (prepare.h).
enum class MethodInput {
    Vpls,   // the VPL set and the gather points (and with them every VPL flag and --bias-compensation)
    Camera  // camera rays alone: the scene, the sky and the camera
};

// The run of a method.
struct MethodResult {
    Image image;                   // the root's: the whole image, emission included
    std::vector<Color> emission;   // what the camera sees directly, per pixel (the EXR's emission layer)
    // A sparse reference's traced pixels (docs/DESIGN.md section 15: the EXR's sampled layer); empty: every pixel.
    std::vector<uint32_t> sampled;
    ShadowRayCounts rays;
    Timings timings;               // the phases it ran (rows, clustering, columns, compensation)
    nlohmann::json report = nlohmann::json::object();  // its own part of the report (`mrcs`, `random`, `seeds`)
    MethodExtras extras;           // what else it hands back, by name (render_settings.h)
    bool measured = false;         // it measured itself against --reference (MRCS's seeds): no `error` block
};

// The size of a run, for the methods' memory estimates.
struct RunSize {
    double pixels = 0.0;
    double vpls = 0.0;  // the bound of the VPL set (0 without one)
    int threads = 1;
};

struct MethodEntry;

// A method made from a render's settings: its flags read and checked.
class Method {
public:
    explicit Method(const MethodEntry& entry) : entry_(entry) {}
    virtual ~Method() = default;
    const MethodEntry& entry() const { return entry_; }

    // Its own parameters under their flag names, resolved (`phase1` as round(2c/3), `mrcs-seed`
    // as --seed): the report's `parameters` and a study's row add them to the shared ones.
    virtual nlohmann::json parameters() const = 0;
    // Adds what it holds beyond the images, VPL set and gather points that every run counts.
    virtual void add_memory(const RunSize&, MemoryEstimate&) const {}
    // Refuses, before any work, what it cannot do at this image size (an Error naming the flag:
    // "--rows 300 exceeds the 16x16 = 256 pixels") and its own outputs where they could not be
    // written (check_output_path, with its made_folder).
    virtual void check_run(int /*width*/, int /*height*/, const RenderOutputs&, const std::string& /*made_folder*/) const {}
    // Renders the prepared input. Every rank calls it alike (docs/DESIGN.md section 10); the image is
    // the root's, the counts every rank's.
    virtual MethodResult render(const PreparedInput& input, const RenderOutputs& outputs) const = 0;

private:
    const MethodEntry& entry_;
};

// A method as the registry lists it.
struct MethodEntry {
    std::string name;
    std::string summary;  // for --help and `mrcs methods`
    MethodInput input;
    std::vector<MethodFlag> flags;
    // Reads its flags from the settings and refuses what it cannot do (an Error naming the flag).
    std::unique_ptr<Method> (*create)(const RenderSettings& settings, const RenderOutputs& outputs);
};

// Every method, in the registry's order.
const std::vector<const MethodEntry*>& methods();
// The registry as JSON, for scripts (`mrcs methods --json`, `mrcs.registry()`): each method's name,
// summary, input ("vpls" or "camera") and flags (name, default, allowed, help).
nlohmann::json registry_json();
// The method of that name, or an Error listing the names.
const MethodEntry& find_method(const std::string& name);
// "a", "a or b", "a, b or c", for messages.
std::string either(const std::vector<std::string>& names);
// "full, mrcs or random": the names of the methods that render from `input`, for messages.
std::string method_names(MethodInput input);
// The method of the settings, made: a flag given (RenderSettings::given, a method flag) that it does
// not read is refused first, naming the flag and the method.
std::unique_ptr<Method> make_method(const RenderSettings& settings, const RenderOutputs& outputs);

// How every VPL method ends (docs/DESIGN.md section 3): with --bias-compensation, what the clamp removed
// from the light of `lights` (the VPLs the image was rendered with) is added to each pixel's
// radiance, in gather point order; then the image (the root's) with the emission seen directly.
void finish_vpl_render(const PreparedInput& input, const std::vector<Vpl>& lights, std::vector<dvec3>& radiance,
                       MethodResult& result);
// The same for gather points shaded by sets of lights (render_light_sets): each compensated for its own set.
void finish_vpl_render(const PreparedInput& input, const LightSets& sets,
                       const std::vector<uint32_t>& set_of_point, std::vector<dvec3>& radiance, MethodResult& result);

// --seeds K (docs/DESIGN.md section 4.8) for a random VPL method: K estimates on the same VPLs, the
// method's seeds first_seed..first_seed+K-1, the first already rendered as `first` (the root's
// image), each `estimate(seed)` the VPL radiance of another (complete on the root), every one's
// relative RMSE against --reference or the full render. Every rank calls it alike; the report's
// `seeds` block on the root, null elsewhere.
nlohmann::json seed_study(const PreparedInput& input, const RenderOutputs& outputs, uint64_t first_seed, int seeds,
                          const Image& first, const std::function<std::vector<dvec3>(uint64_t seed)>& estimate);

}  // namespace mrcs
