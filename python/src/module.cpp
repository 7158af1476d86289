// The compiled half of `import mrcs` (docs/DESIGN.md section 16): the library's render pipeline, its
// flags, its metrics and its study runner, with every render on a thread of its own so Python
// keeps the GIL free, hears Ctrl-C and sees the progress.
#include "mrcs/compare.h"
#include "mrcs/matrix.h"
#include "mrcs/method.h"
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
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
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
Args parse(std::vector<std::string> tokens, void (*add_flags)(CLI::App&, Args&)) {
    Args args;
    CLI::App app;
    add_flags(app, args);
    std::reverse(tokens.begin(), tokens.end());  // CLI11 takes its arguments last first
    try {
        app.parse(tokens);
    } catch (const CLI::ParseError& e) {
        throw Error(e.what());
    }
    return args;
}

nb::object to_python(const nlohmann::json& json) {
    return nb::module_::import_("json").attr("loads")(json.dump());
}

// A scene loaded once, with what its renders made (BVH, VPL sets, gather points) kept for the next.
struct PyScene {
    std::string path;
    std::shared_ptr<RenderCache> cache = std::make_shared<RenderCache>();
};

// One render, in memory until saved.
struct PyRender {
    RenderResult result;
    RenderOutputs outputs;
};

using FloatArray = nb::ndarray<nb::numpy, const float>;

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

// `keep`: the method's extras to keep (RenderOutputs::keep).
PyRender render_scene(const PyScene& scene, const std::string& method, const nb::object& progress,
                      const nb::dict& flags, const std::set<std::string>& keep = {}) {
    std::vector<std::string> tokens = command_line(scene.path, flags);
    tokens.insert(tokens.begin() + 1, {"--method", method});
    RenderArgs args = parse<RenderArgs>(tokens, add_render_flags);
    args.outputs.keep = keep;
    const bool write = flags.contains("output");
    std::shared_ptr<RenderCache> cache = scene.cache;
    PyRender r = run_watched(
        [&] {
            ThreadScope threads(args.threads);
            PyRender made{render(args.settings, args.outputs, *cache, Ranks::self()), args.outputs};
            if (write) write_render(made.result, made.outputs);
            return made;
        },
        progress);
    return r;
}

// A float32 numpy array of `shape` over `values`, which it owns from now on.
nb::ndarray<nb::numpy, float> owned_array(std::vector<float> values, const std::vector<size_t>& shape) {
    auto* owned = new std::vector<float>(std::move(values));
    const nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<float>*>(p); });
    return nb::ndarray<nb::numpy, float>(owned->data(), shape.size(), shape.data(), owner);
}

}  // namespace

}  // namespace mrcs

NB_MODULE(_mrcs, m) {
    using namespace mrcs;
    set_flush_denormals();  // before anything starts TBB on this thread
    Progress::silence();    // progress goes to Python's callback, not to stderr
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
        .def("__repr__", [](const PyScene& s) { return "mrcs.Scene('" + s.path + "')"; });
    m.def("load", [](const std::string& path) {
        PyScene scene{path};
        RenderSettings settings;
        settings.scene = path;
        Timings timings;
        std::vector<std::string> reused;
        scene.cache->scene(settings, timings, reused);
        return scene;
    }, "path"_a, "Loads a glTF scene and builds its BVH; its renders keep their VPL sets and gather points for the next.");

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

    m.def("_render", [](const PyScene& scene, const std::string& method, const nb::object& progress, const nb::dict& flags) {
        return render_scene(scene, method, progress, flags);
    }, "scene"_a, "method"_a, "progress"_a.none(), "flags"_a);

    m.def("_matrix", [](const PyScene& scene, const nb::object& progress, const nb::dict& flags) {
        const RenderArgs args = parse<RenderArgs>(command_line(scene.path, flags), add_matrix_flags);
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

    m.def("_compare", [](const ImageArray& test, const ImageArray& reference, const std::optional<ImageArray>& emission,
                         const std::optional<ImageArray>& pixels, bool sample) {
        const Image mask = emission ? to_image(*emission) : Image(), selection = pixels ? to_image(*pixels) : Image();
        return to_python(to_json(compare_images(to_image(test), to_image(reference), emission ? &mask : nullptr,
                                                pixels ? &selection : nullptr, sample)));
    }, "test"_a, "reference"_a, "emission"_a = nb::none(), "pixels"_a = nb::none(), "sample"_a = false);

    m.def("_batch", [](const std::string& path, bool force, int threads, const nb::object& progress) {
        const ParsedStudy study = parse_study(path);
        StudyOptions options;
        options.force = force;
        options.threads = threads;
        run_watched([&] { run_study(study, options); return study.study.output; }, progress);
        return study.study.output;
    }, "path"_a, "force"_a, "threads"_a, "progress"_a.none());
}
