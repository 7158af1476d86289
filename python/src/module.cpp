// The compiled half of `import mrcs` (docs/DESIGN.md section 16): the library's render pipeline, its
// flags, its metrics, its study runner, its EXR files and its scenes, with every render on a thread
// of its own so Python keeps the GIL free, hears Ctrl-C and sees the progress, and the library's
// log in Python's `logging`.
#include "mrcs/compare.h"
#include "mrcs/image_io.h"
#include "mrcs/log.h"
#include "mrcs/matrix.h"
#include "mrcs/method.h"
#include "mrcs/output_paths.h"
#include "mrcs/parse_error.h"
#include "mrcs/methods/mrcs_method.h"
#include "mrcs/pipeline.h"
#include "mrcs/progress.h"
#include "mrcs/render_flags.h"
#include "mrcs/settings.h"
#include "mrcs/study_runner.h"
#include "mrcs/threading.h"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

namespace nb = nanobind;
using namespace nb::literals;

namespace mrcs {

namespace {

// How often the waiting thread looks for Ctrl-C and passes the progress on.
constexpr auto kPoll = std::chrono::milliseconds(50);

// Runs work() on a thread of its own, FTZ/DAZ set before it starts TBB, while this one (holding
// the GIL only between waits) calls progress(label, done, total) as loops advance and, at Ctrl-C
// or an exception from progress, stops work()'s loops (its own StopFlag: renders waited on by
// other Python threads go on) and raises that once work() ends.
template <class Work>
auto run_watched(Work work, const nb::object& progress) {
    using Result = decltype(work());
    std::optional<Result> result;
    std::exception_ptr work_error, python_error;
    std::mutex mutex;
    std::condition_variable finished;
    bool done = false;
    StopFlag stop{false};
    {
        nb::gil_scoped_release release;
        std::thread worker([&] {
            set_flush_denormals();
            const StopScope scope(stop);
            try {
                result.emplace(work());
            } catch (...) {
                work_error = std::current_exception();
            }
            const std::lock_guard<std::mutex> lock(mutex);
            done = true;
            finished.notify_one();
        });
        std::optional<ProgressState> shown;
        std::unique_lock<std::mutex> lock(mutex);
        while (!finished.wait_for(lock, kPoll, [&] { return done; })) {
            if (python_error) continue;
            lock.unlock();
            nb::gil_scoped_acquire acquire;
            try {
                if (PyErr_CheckSignals() != 0) throw nb::python_error();
                const std::optional<ProgressState> now = current_progress();
                if (!progress.is_none() && now && now->total > 0 &&
                    !(shown && shown->label == now->label && shown->done == now->done)) {
                    progress(now->label, now->done, now->total);
                    shown = now;
                }
            } catch (...) {
                python_error = std::current_exception();
                stop = true;
            }
            lock.lock();
        }
        lock.unlock();
        worker.join();
    }
    if (python_error) std::rethrow_exception(python_error);
    if (work_error) std::rethrow_exception(work_error);
    return std::move(*result);
}

// Keyword arguments as a command line: name_x=v as --name-x v, True as the bare flag, False and None
// left out, lists comma separated.
std::vector<std::string> command_line(const std::string& scene, const nb::dict& flags) {
    std::vector<std::string> tokens = {scene};
    for (const auto& [key, value] : flags) {
        std::string name = nb::cast<std::string>(key);
        std::replace(name.begin(), name.end(), '_', '-');
        if (value.is_none() || (nb::isinstance<nb::bool_>(value) && !nb::cast<bool>(value))) continue;
        tokens.push_back("--" + name);
        if (nb::isinstance<nb::bool_>(value)) continue;
        if (nb::isinstance<nb::list>(value) || nb::isinstance<nb::tuple>(value)) {
            std::string joined;
            for (nb::handle item : value) joined += (joined.empty() ? "" : ",") + nb::cast<std::string>(nb::str(item));
            tokens.push_back(joined);
        } else {
            tokens.push_back(nb::cast<std::string>(nb::str(value)));
        }
    }
    return tokens;
}

// The command line parsed by the command's own CLI11 flags (add_render_flags, add_matrix_flags),
// so the checks and their messages are the command line's.
template <class Args>
Args parse(std::vector<std::string> tokens, void (*add_flags)(CLI::App&, Args&), const char* command) {
    Args args;
    CLI::App app;
    add_flags(app, args);
    std::reverse(tokens.begin(), tokens.end());  // CLI11 takes its arguments last first
    try {
        app.parse(tokens);
    } catch (const CLI::ParseError& e) {
        throw UsageError(parse_error_text(app, command, e));
    }
    return args;
}

nb::object to_python(const nlohmann::json& json) {
    return nb::module_::import_("json").attr("loads")(json.dump());
}

// The library's messages as records of the `logging` logger "mrcs" (progress lines at DEBUG), from
// whichever thread logs them: renders run with the GIL released, so it is free to take.
void to_logging(LogLevel level, const std::string& message) {
#if PY_VERSION_HEX >= 0x030D0000
    if (!Py_IsInitialized() || Py_IsFinalizing()) return;
#else
    if (!Py_IsInitialized() || _Py_IsFinalizing()) return;
#endif
    nb::gil_scoped_acquire gil;
    const int python_level = level == LogLevel::Warning ? 30 : level == LogLevel::Info ? 20 : 10;
    try {
        nb::module_::import_("logging").attr("getLogger")("mrcs").attr("log")(python_level, message);
    } catch (nb::python_error& e) {
        e.discard_as_unraisable("mrcs's log sink");
    }
}

// A scene loaded once, with what its renders made (BVH, VPL sets, gather points) kept for the next.
struct PyScene {
    std::string path;
    std::shared_ptr<RenderCache> cache = std::make_shared<RenderCache>();
    std::shared_ptr<const LoadedScene> loaded;  // by load(); a scene made at its first render has none
};

nlohmann::json xyz(const vec3& v) { return {v.x, v.y, v.z}; }

// What Python's Scene lists: cameras, lights, materials, bounds (python/mrcs/_scenes.py).
nlohmann::json describe(const Scene& s) {
    nlohmann::json cameras = nlohmann::json::array(), lights = nlohmann::json::array(), materials = nlohmann::json::array();
    const float aspect = s.image_size ? static_cast<float>(s.image_size->x) / static_cast<float>(s.image_size->y) : 1.0f;
    for (const Camera& c : s.cameras) {
        const bool perspective = c.projection == Camera::Projection::Perspective;
        const mat4& m = c.camera_to_world;
        cameras.push_back({{"name", c.name}, {"projection", perspective ? "perspective" : "orthographic"},
                           {"position", xyz(vec3(m[3]))}, {"direction", xyz(-glm::normalize(vec3(m[2])))},
                           {"up", xyz(glm::normalize(vec3(m[1])))}, {"yfov", perspective ? nlohmann::json(c.yfov) : nullptr},
                           {"ymag", perspective ? nullptr : nlohmann::json(c.ymag)}, {"aspect", aspect}});
    }
    for (const AreaLight& l : s.area_lights) {
        // Where it is: its area-weighted centroid; which way it faces: its area-weighted normal, if it
        // has one (a closed emitter faces every way).
        vec3 centroid(0.0f), normal(0.0f);
        for (uint32_t t : l.triangles) {
            const glm::uvec3& i = s.triangles[t];
            centroid += s.triangle_area(t) / 3.0f * (s.positions[i.x] + s.positions[i.y] + s.positions[i.z]);
            normal += s.triangle_area(t) * s.triangle_normal(t);
        }
        const bool faces = glm::length(normal) > 1e-3f * l.area;
        lights.push_back({{"kind", "area"}, {"position", xyz(centroid / l.area)},
                          {"direction", faces ? xyz(glm::normalize(normal)) : nullptr}, {"power", xyz(l.power())},
                          {"irradiance", nullptr}, {"area", l.area}});
    }
    for (const PunctualLight& l : s.punctual_lights) {
        const bool spot = l.type == PunctualLight::Type::Spot;
        lights.push_back({{"kind", spot ? "spot" : "point"}, {"position", xyz(l.position)},
                          {"direction", spot ? xyz(l.direction) : nullptr}, {"power", xyz(l.power())},
                          {"irradiance", nullptr}, {"area", nullptr}});
    }
    for (const DirectionalLight& l : s.directional_lights)
        lights.push_back({{"kind", "directional"}, {"position", nullptr}, {"direction", xyz(l.direction)},
                          {"power", nullptr}, {"irradiance", xyz(l.irradiance)}, {"area", nullptr}});
    for (const Material& m : s.materials)
        materials.push_back({{"name", m.name}, {"base_color", xyz(m.base_color)}, {"emission", xyz(m.emission)},
                             {"textured", m.texture >= 0}});
    const Bounds b = s.bounds();
    return {{"triangles", s.triangles.size()}, {"cameras", cameras}, {"lights", lights}, {"materials", materials},
            {"bounds", {{"min", xyz(b.lower)}, {"max", xyz(b.upper)}, {"diagonal", b.diagonal()}}}};
}

// One render, in memory until saved.
struct PyRender {
    RenderResult result;
    RenderOutputs outputs;
};

using FloatArray = nb::ndarray<nb::numpy, const float>;
// Any float32 C-contiguous array, as numpy gives it after np.ascontiguousarray(x, np.float32).
using AnyFloatArray = nb::ndarray<const float, nb::c_contig, nb::device::cpu>;

// A view of `data` (rows x columns x channels floats, channels 1: rows x columns) kept alive by `owner`.
FloatArray view(const float* data, int height, int width, int channels, nb::handle owner) {
    const size_t shape[3] = {static_cast<size_t>(height), static_cast<size_t>(width), static_cast<size_t>(channels)};
    return FloatArray(data, channels == 1 ? 2 : 3, shape, owner);
}

const ImageLayer* find_layer(const PyRender& r, const std::string& name) {
    for (const ImageLayer& l : r.result.layers)
        if (l.name == name) return &l;
    return nullptr;
}

const ImageLayer& layer(const PyRender& r, const std::string& name) {
    if (const ImageLayer* l = find_layer(r, name)) return *l;
    throw Error("internal: no layer " + name);
}

// H x W x 3 float32, C-contiguous, as numpy gives it after np.ascontiguousarray(x, np.float32).
using ImageArray = nb::ndarray<const float, nb::shape<-1, -1, 3>, nb::c_contig, nb::device::cpu>;

Image to_image(const ImageArray& a) {
    Image image(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
    std::copy(a.data(), a.data() + a.size(), &image.pixels[0][0]);
    return image;
}

// mrcs.write_exr's layers (a dict's items: no name twice): H x W (one channel) or H x W x 1 or 3
// arrays, named as write_exr names them.
std::vector<ImageLayer> to_layers(const std::vector<std::pair<std::string, AnyFloatArray>>& arrays, const Image& image) {
    std::vector<ImageLayer> layers;
    for (const auto& [name, a] : arrays) {
        const std::string what = "write_exr: layer '" + name + "'";
        if (name.empty() || name == "RGB" || name.find('.') != std::string::npos)
            throw Error(what + ": a layer's name must be non-empty, not RGB, and without '.'");
        const int channels = a.ndim() == 2 ? 1 : a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 0;
        const bool fits = (channels == 1 || channels == 3) && a.shape(0) == static_cast<size_t>(image.height) &&
                          a.shape(1) == static_cast<size_t>(image.width);
        if (!fits) {
            std::string shape;
            for (size_t k = 0; k < a.ndim(); ++k) shape += (k ? " x " : "") + std::to_string(a.shape(k));
            throw Error(what + ": expected " + std::to_string(image.height) + " x " + std::to_string(image.width) +
                        " (x 1 or 3) as the image, not " + (shape.empty() ? "a scalar" : shape));
        }
        layers.push_back({name, channels, std::vector<float>(a.data(), a.data() + a.size())});
    }
    return layers;
}

// A float32 numpy array of `shape` over `values`, which it owns from now on.
nb::ndarray<nb::numpy, float> owned_array(std::vector<float> values, const std::vector<size_t>& shape) {
    auto* owned = new std::vector<float>(std::move(values));
    const nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<float>*>(p); });
    return nb::ndarray<nb::numpy, float>(owned->data(), shape.size(), shape.data(), owner);
}

// `keep`: the method's extras to keep (RenderOutputs::keep). `on_pass`: None, or a callable(pass,
// mean image, stats) called after each pass (RenderOutputs::on_pass), from the render's thread
// with the GIL taken.
PyRender render_scene(const PyScene& scene, const std::string& method, const nb::object& progress,
                      const nb::dict& flags, const std::set<std::string>& keep = {},
                      const nb::object& on_pass = nb::none()) {
    std::vector<std::string> tokens = command_line(scene.path, flags);
    tokens.insert(tokens.begin() + 1, {"--method", method});
    RenderArgs args = parse<RenderArgs>(tokens, add_render_flags, "mrcs render");
    args.outputs.keep = keep;
    if (!on_pass.is_none()) {
        // By pointer: the outputs are copied on threads without the GIL, where no reference count may move.
        const nb::object* callback = &on_pass;
        args.outputs.on_pass = [callback](const PassUpdate& u) {
            std::vector<float> values(3 * u.mean.pixels.size());
            std::memcpy(values.data(), u.mean.pixels.data(), values.size() * sizeof(float));
            nb::gil_scoped_acquire gil;
            (*callback)(u.pass, owned_array(std::move(values), {static_cast<size_t>(u.mean.height),
                                                                 static_cast<size_t>(u.mean.width), 3}),
                        to_python(u.stats));
        };
    }
    const bool write = flags.contains("output");
    if (write) check_render_outputs(args.outputs);  // before the work, as the command line
    else args.outputs.tev_name = std::filesystem::path(scene.path).filename().string();  // no file to name it by
    std::shared_ptr<RenderCache> cache = scene.cache;
    PyRender r = run_watched(
        [&] {
            ThreadScope threads(args.threads);
            PyRender made{render(args.settings, args.outputs, *cache, Ranks::self()), args.outputs};
            made.outputs.on_pass = nullptr;  // the callback is the call's, not the Render's
            if (write) write_render(made.result, made.outputs);
            return made;
        },
        progress);
    return r;
}


}  // namespace

}  // namespace mrcs

NB_MODULE(_mrcs, m) {
    using namespace mrcs;
    set_flush_denormals();  // before anything starts TBB on this thread
    set_log_sink(to_logging);
    m.attr("__version__") = MRCS_VERSION;
    nb::exception<Error>(m, "Error", PyExc_ValueError);
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const Interrupted&) {
            PyErr_SetNone(PyExc_KeyboardInterrupt);
        }
    });

    m.def("methods", [] {
        std::vector<std::string> names;
        for (const MethodEntry* e : mrcs::methods()) names.push_back(e->name);
        return names;
    }, "The registry's method names, in its order.");
    m.def("registry", [] { return to_python(registry_json()); },
          "The registry as `mrcs methods --json` prints it: [{name, summary, input (vpls|camera), flags}].");
    m.def("_settings", [] { return to_python(settings_json()); },
          "Every flag of render and matrix as settings.h describes it: [{name, kind, default, help, allowed, "
          "choices, methods, commands}], for the keyword parameters of mrcs.render and mrcs.matrix.");

    nb::class_<PyScene>(m, "Scene")
        .def_ro("path", &PyScene::path)
        .def_static("_fresh", [](const std::string& path) { return PyScene{path}; }, "A scene loaded at its first render.")
        .def("_describe", [](const PyScene& s) {
            if (!s.loaded) throw Error("internal: " + s.path + " is loaded at its first render, not by load()");
            return to_python(describe(s.loaded->scene));
        }, "Its cameras, lights, materials and bounds (a scene from load()).");
    m.def("load", [](const std::string& path) {
        PyScene scene{path};
        RenderSettings settings;
        settings.scene = path;
        Timings timings;
        std::vector<std::string> reused;
        scene.loaded = scene.cache->scene(settings, timings, reused);
        return scene;
    }, "path"_a, "Loads a glTF scene and builds its BVH; its renders keep their VPL sets and gather points for the next.");

    m.def("_read_exr", [](const std::string& path) {
        ImageLayers file = read_layers(path);
        nb::dict layers;
        const size_t height = static_cast<size_t>(file.height), width = static_cast<size_t>(file.width);
        for (ImageLayer& l : file.layers) {
            std::vector<size_t> shape = {height, width};
            if (l.channels > 1) shape.push_back(static_cast<size_t>(l.channels));
            layers[l.name.c_str()] = owned_array(std::move(l.data), shape);
        }
        return layers;
    }, "path"_a);
    m.def("_write_exr", [](const std::string& path, const ImageArray& image,
                           const std::vector<std::pair<std::string, AnyFloatArray>>& layers) {
        const std::string extension = std::filesystem::path(path).extension().string();
        if (extension != ".exr" && extension != ".EXR") throw Error(path + ": write_exr writes an EXR: give a path ending in .exr");
        const Image rgb = to_image(image);
        write_exr(path, rgb, to_layers(layers, rgb));
    }, "path"_a, "image"_a, "layers"_a);

    nb::class_<PyRender>(m, "Render")
        .def_prop_ro("image", [](nb::handle self) {
            const Image& image = nb::cast<const PyRender&>(self).result.image;
            return view(&image.pixels[0][0], image.height, image.width, 3, self);
        }, "The image, emission included: H x W x 3 float32 (read only).")
        .def_prop_ro("emission", [](nb::handle self) {
            const PyRender& r = nb::cast<const PyRender&>(self);
            return view(layer(r, "emission").data.data(), r.result.image.height, r.result.image.width, 3, self);
        }, "What the camera sees directly: H x W x 3 float32.")
        .def_prop_ro("sampled", [](nb::handle self) -> nb::object {
            const PyRender& r = nb::cast<const PyRender&>(self);
            const ImageLayer* l = find_layer(r, "sampled");
            if (!l) return nb::none();
            return nb::cast(view(l->data.data(), r.result.image.height, r.result.image.width, 3, self));
        }, "A sparse reference's (method='path', pixels=N): 1 where a pixel was traced, 0 elsewhere, H x W x 3 "
           "float32 as the EXR's sampled layer; None for a whole image.")
        .def_prop_ro("aovs", [](nb::handle self) {
            const PyRender& r = nb::cast<const PyRender&>(self);
            nb::dict aovs;
            for (const ImageLayer& l : r.result.layers)
                if (l.name != "emission" && l.name != "sampled")
                    aovs[l.name.c_str()] = view(l.data.data(), r.result.image.height, r.result.image.width, l.channels, self);
            return aovs;
        }, "With aovs=True: albedo and normal (H x W x 3) and depth (H x W); else empty.")
        .def_prop_ro("report", [](const PyRender& r) { return to_python(r.result.report); },
                     "The report as `mrcs render` writes it (with `outputs` once saved).")
        .def("save", [](PyRender& r, const std::string& path, const std::optional<std::string>& png,
                        const std::optional<std::string>& report) {
            r.outputs.exr = path;
            r.outputs.png = png.value_or("");
            r.outputs.report = report.value_or("");
            return to_python(write_render(r.result, r.outputs));
        }, "path"_a, "png"_a = nb::none(), "report"_a = nb::none(),
           "Writes the EXR, the PNG (default: PATH with .png) and the report (PATH with .json) as `mrcs render` does.");

    m.def("_render", [](const PyScene& scene, const std::string& method, const nb::object& progress, const nb::dict& flags,
                        const nb::object& on_pass) {
        return render_scene(scene, method, progress, flags, {}, on_pass);
    }, "scene"_a, "method"_a, "progress"_a.none(), "flags"_a, "on_pass"_a.none());

    m.def("_matrix", [](const PyScene& scene, const nb::object& progress, const nb::dict& flags) {
        const RenderArgs args = parse<RenderArgs>(command_line(scene.path, flags), add_matrix_flags, "mrcs matrix");
        std::shared_ptr<RenderCache> cache = scene.cache;
        auto [values, pixels, vpls] = run_watched(
            [&] {
                ThreadScope threads(args.threads);
                const PreparedMatrix m = prepare_matrix(args, *cache);
                std::vector<float> a;
                a.reserve(m.pixels * m.vpls * 3);
                compute_matrix(m, [&](const float* v, size_t count) { a.insert(a.end(), v, v + count); });
                return std::make_tuple(std::move(a), m.pixels, m.vpls);
            },
            progress);
        return owned_array(std::move(values), {pixels, vpls, 3});
    }, "scene"_a, "progress"_a.none(), "flags"_a);

    m.def("_reduced_matrix", [](const PyScene& scene, const nb::object& progress, const nb::dict& flags) {
        PyRender r = render_scene(scene, "mrcs", progress, flags, {kReducedMatrixExtra});
        ReducedMatrixData kept = std::any_cast<ReducedMatrixData>(std::move(r.result.extras.at(kReducedMatrixExtra)));
        r.result.extras.erase(kReducedMatrixExtra);
        return nb::make_tuple(owned_array(std::move(kept.rows), {kept.blocks, kept.vpls, 3}),
                              to_python(kept.clusters), std::move(r));
    }, "scene"_a, "progress"_a.none(), "flags"_a);

    // compare_images() and relative_error_map() take the same arguments.
    auto comparison = [](auto measure) {
        return [measure](const ImageArray& test, const ImageArray& reference, const std::optional<ImageArray>& emission,
                         const std::optional<ImageArray>& pixels, bool sample,
                         const std::optional<ImageArray>& test_emission, bool allow_nonfinite) {
            auto image = [](const std::optional<ImageArray>& a) { return a ? to_image(*a) : Image(); };
            const Image mask = image(emission), selection = image(pixels), test_mask = image(test_emission);
            return measure(to_image(test), to_image(reference),
                           CompareOptions{emission ? &mask : nullptr, pixels ? &selection : nullptr, sample,
                                          test_emission ? &test_mask : nullptr, allow_nonfinite});
        };
    };
    m.def("_compare", comparison([](const Image& test, const Image& reference, const CompareOptions& options) {
        return to_python(to_json(compare_images(test, reference, options)));
    }), "test"_a, "reference"_a, "emission"_a = nb::none(), "pixels"_a = nb::none(), "sample"_a = false,
       "test_emission"_a = nb::none(), "allow_nonfinite"_a = false);
    m.def("_relative_error_map", comparison([](const Image& test, const Image& reference, const CompareOptions& options) {
        std::vector<float> map = relative_error_map(test, reference, options);
        return owned_array(std::move(map), {static_cast<size_t>(reference.height), static_cast<size_t>(reference.width)});
    }), "test"_a, "reference"_a, "emission"_a = nb::none(), "pixels"_a = nb::none(), "sample"_a = false,
       "test_emission"_a = nb::none(), "allow_nonfinite"_a = false);

    m.def("_batch", [](const std::string& path, bool force, int threads, const nb::object& progress) {
        const ParsedStudy study = parse_study(path);
        StudyOptions options;
        options.force = force;
        options.threads = threads;
        run_watched([&] { run_study(study, options); return study.study.output; }, progress);
        return study.study.output;
    }, "path"_a, "force"_a, "threads"_a, "progress"_a.none());
}
