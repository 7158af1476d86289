#include "mrcs/passes.h"

#include "mrcs/compare.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/log.h"
#include "mrcs/method.h"
#include "mrcs/prepare.h"
#include "mrcs/render_observer.h"
#include "mrcs/threading.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

namespace mrcs {

RenderSettings pass_settings(const RenderSettings& s, const MethodEntry& method, int pass) {
    RenderSettings p = s;
    p.passes = 1;
    p.time_budget = 0.0;
    p.clamp_decay = 0.0;
    p.resume.clear();
    for (const char* name : {"passes", "time-budget", "clamp-decay", "resume"}) p.given.erase(name);
    const uint64_t k = static_cast<uint64_t>(pass);
    p.seed = s.seed + k;
    for (const MethodFlag& f : method.flags)
        if (f.pass_seed && s.method_flags.given(f))
            p.method_flags.set(f.name, std::to_string(static_cast<uint64_t>(s.method_flags.whole(f)) + k));
    if (pass > 0) p.clamp_distance = s.clamp_distance * std::pow(pass + 1.0, -s.clamp_decay);
    return p;
}

PassSums::PassSums(int width, int height) : width_(width), height_(height) {
    const size_t n = 3 * static_cast<size_t>(width) * height;
    for (Sum* s : {&image_, &squares_, &emission_}) {
        s->hi.assign(n, 0.0f);
        s->lo.assign(n, 0.0f);
    }
}

void PassSums::Sum::add(size_t i, double x) {
    const double s = value(i) + x;
    hi[i] = static_cast<float>(s);
    lo[i] = static_cast<float>(s - static_cast<double>(hi[i]));
}

void PassSums::add(const Image& image, const std::vector<Color>& emission) {
    if (image.width != width_ || image.height != height_ || emission.size() != image.pixels.size())
        throw Error("internal: a pass of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                    " added to the sums of " + std::to_string(width_) + "x" + std::to_string(height_));
    const FlushDenormalsScope mode;
    for (size_t p = 0; p < image.pixels.size(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double x = image.pixels[p][c];
            image_.add(3 * p + c, x);
            squares_.add(3 * p + c, x * x);
            emission_.add(3 * p + c, emission[p][c]);
        }
    ++count_;
}

Image PassSums::mean() const {
    Image image(width_, height_);
    const double k = count_;
    for (size_t p = 0; p < image.pixels.size(); ++p)
        for (int c = 0; c < 3; ++c) image.pixels[p][c] = static_cast<float>(image_.value(3 * p + c) / k);
    return image;
}

std::vector<Color> PassSums::mean_emission() const {
    std::vector<Color> e(static_cast<size_t>(width_) * height_);
    const double k = count_;
    for (size_t p = 0; p < e.size(); ++p)
        for (int c = 0; c < 3; ++c) e[p][c] = static_cast<float>(emission_.value(3 * p + c) / k);
    return e;
}

double PassSums::relative_standard_error() const {
    if (count_ < 2) return std::numeric_limits<double>::quiet_NaN();
    const double k = count_;
    double variance = 0.0, square = 0.0;
    const size_t pixels = static_cast<size_t>(width_) * height_;
    for (size_t p = 0; p < pixels; ++p) {
        if (emission_.value(3 * p) > 0.0 || emission_.value(3 * p + 1) > 0.0 || emission_.value(3 * p + 2) > 0.0)
            continue;  // sees an emitter in some pass: left out, as every metric leaves it
        for (int c = 0; c < 3; ++c) {
            const double s = image_.value(3 * p + c), m = s / k;
            variance += std::max(0.0, (squares_.value(3 * p + c) - s * m) / (k - 1.0)) / k;
            square += m * m;
        }
    }
    return square > 0.0 ? std::sqrt(variance / square) : std::numeric_limits<double>::quiet_NaN();
}

namespace {

const char* const kLayerNames[3][2] = {
    {"pass_sum", "pass_sum_low"}, {"pass_squares", "pass_squares_low"}, {"pass_emission", "pass_emission_low"}};

const ImageLayer* find_layer(const ImageLayers& file, const std::string& name) {
    for (const ImageLayer& l : file.layers)
        if (l.name == name && l.channels == 3) return &l;
    return nullptr;
}

}  // namespace

std::vector<ImageLayer> PassSums::layers() const {
    std::vector<ImageLayer> out;
    const Sum* sums[3] = {&image_, &squares_, &emission_};
    for (int k = 0; k < 3; ++k) {
        out.push_back({kLayerNames[k][0], 3, sums[k]->hi});
        out.push_back({kLayerNames[k][1], 3, sums[k]->lo});
    }
    return out;
}

PassSums PassSums::from_file(const ImageLayers& file, int passes, const std::string& path) {
    PassSums sums(file.width, file.height);
    const size_t n = 3 * static_cast<size_t>(file.width) * file.height;
    if (passes == 1 && !find_layer(file, kLayerNames[0][0])) {  // a single pass is its image
        const ImageLayer* rgb = find_layer(file, "RGB");
        const ImageLayer* emission = find_layer(file, "emission");
        if (!rgb || !emission) throw Error(path + ": --resume needs its RGB and emission layers");
        Image image(file.width, file.height);
        std::vector<Color> e(image.pixels.size());
        for (size_t p = 0; p < e.size(); ++p)
            for (int c = 0; c < 3; ++c) {
                image.pixels[p][c] = rgb->data[3 * p + c];
                e[p][c] = emission->data[3 * p + c];
            }
        sums.add(image, e);
        return sums;
    }
    Sum* targets[3] = {&sums.image_, &sums.squares_, &sums.emission_};
    for (int k = 0; k < 3; ++k) {
        const ImageLayer* hi = find_layer(file, kLayerNames[k][0]);
        const ImageLayer* lo = find_layer(file, kLayerNames[k][1]);
        if (!hi || !lo || hi->data.size() != n || lo->data.size() != n)
            throw Error(path + ": --resume needs the layers " + kLayerNames[k][0] + " and " + kLayerNames[k][1] +
                        " that a progressive render writes");
        targets[k]->hi = hi->data;
        targets[k]->lo = lo->data;
    }
    sums.count_ = passes;
    return sums;
}

namespace {

constexpr int kUnlimitedPasses = 1 << 20;  // --passes' largest value

// What the root needs of a pass, whichever rank rendered it.
struct PassImage {
    Image image;
    std::vector<Color> emission;
    nlohmann::json report;
};

std::vector<Color> emission_of(const RenderResult& r) {
    for (const ImageLayer& l : r.layers)
        if (l.name == "emission") {
            std::vector<Color> e(l.data.size() / 3);
            std::memcpy(e.data(), l.data.data(), e.size() * sizeof(Color));
            return e;
        }
    throw Error("internal: a pass without its emission layer");
}

std::string pack(const PassImage& p) {
    static_assert(sizeof(Color) == 3 * sizeof(float));
    const std::string report = p.report.dump();
    const uint64_t head[3] = {static_cast<uint64_t>(p.image.width), static_cast<uint64_t>(p.image.height), report.size()};
    const size_t image_bytes = p.image.pixels.size() * sizeof(Color);
    std::string bytes(sizeof head + 2 * image_bytes + report.size(), '\0');
    char* out = bytes.data();
    std::memcpy(out, head, sizeof head);
    std::memcpy(out + sizeof head, p.image.pixels.data(), image_bytes);
    std::memcpy(out + sizeof head + image_bytes, p.emission.data(), image_bytes);
    std::memcpy(out + sizeof head + 2 * image_bytes, report.data(), report.size());
    return bytes;
}

PassImage unpack(const std::string& bytes) {
    uint64_t head[3];
    std::memcpy(head, bytes.data(), sizeof head);
    PassImage p{Image(static_cast<int>(head[0]), static_cast<int>(head[1])), {}, {}};
    const size_t image_bytes = p.image.pixels.size() * sizeof(Color);
    p.emission.resize(p.image.pixels.size());
    std::memcpy(p.image.pixels.data(), bytes.data() + sizeof head, image_bytes);
    std::memcpy(p.emission.data(), bytes.data() + sizeof head + image_bytes, image_bytes);
    p.report = nlohmann::json::parse(bytes.substr(sizeof head + 2 * image_bytes, head[2]));
    return p;
}

Timings timings_of(const nlohmann::json& j) {
    Timings t;
    t.vpls = j.value("vpls", 0.0);
    t.gather = j.value("gather", 0.0);
    t.rows = j.value("rows", 0.0);
    t.clustering = j.value("clustering", 0.0);
    t.columns = j.value("columns", 0.0);
    t.compensation = j.value("compensation", 0.0);
    return t;  // load and bvh: the scene is loaded once, before the passes
}

ShadowRayCounts rays_of(const nlohmann::json& j) {
    return {j.value("rows", uint64_t(0)), j.value("columns", uint64_t(0)), j.value("compensation", uint64_t(0))};
}

// A pass's entry in the report's passes block: its seeds and clamp, seconds and shadow rays.
nlohmann::json pass_entry(const MethodEntry& method, int pass, int rank, const nlohmann::json& report) {
    const nlohmann::json& parameters = report["parameters"];
    nlohmann::json e = {{"pass", pass},       {"seed", report["seed"]}, {"clamp-distance", parameters["clamp-distance"]},
                        {"seconds", report["timings"]["total"]}, {"shadow_rays", report["shadow_rays"]},
                        {"vpls", report["vpls"]}, {"rank", rank}};
    for (const MethodFlag& f : method.flags)
        if (f.pass_seed && parameters.contains(f.name)) e[f.name] = parameters[f.name];
    return e;
}

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

// What the mean converges to, and what cannot converge, in words (the report's and the log's).
std::string convergence(const RenderSettings& s) {
    if (s.clamp_distance <= 0.0) return "the unclamped light transport of --levels (no clamp)";
    if (s.bias_compensation) return "the unclamped light transport of --levels (--bias-compensation in every pass)";
    if (s.clamp_decay > 0.0) return "the unclamped light transport of --levels (the clamp shrinks by --clamp-decay)";
    return "the clamped image: every pass clamps at --clamp-distance, so the light it removes near surfaces never "
           "comes back; add --bias-compensation or --clamp-decay to converge to the unclamped transport";
}

std::vector<std::string> convergence_notes(const RenderSettings& s) {
    std::vector<std::string> notes;
    if (s.vpl.jitter) return notes;
    if (s.spp == 1 && s.edge_spp == 0)
        notes.push_back("without --jitter every pass puts its gather point at the pixel centre: edges cannot converge");
    notes.push_back("without --jitter the hemicube rays keep to their texel centres (only the hemicube's turn about "
                    "the normal is drawn per pass) and a glTF sun's grid to its cell centres: their discretisation "
                    "stays");
    return notes;
}

// The parameter a resumed file differs in, in words; empty where none does.
std::string differing_setting(const nlohmann::json& file, const nlohmann::json& now) {
    nlohmann::json keys = file;
    keys.update(now);
    for (const auto& [key, value] : keys.items()) {
        const nlohmann::json a = file.value(key, nlohmann::json()), b = now.value(key, nlohmann::json());
        if (a != b)
            return "--" + key + " " + (a.is_null() ? std::string("(not set)") : a.dump()) + ", not " +
                   (b.is_null() ? std::string("(not set)") : b.dump());
    }
    return {};
}

// The parameters that must match for a resume: all but how many passes to make.
nlohmann::json resumable(nlohmann::json parameters) {
    parameters.erase("passes");
    parameters.erase("time-budget");
    return parameters;
}

// Why a file's passes (its header's state) cannot be continued by a render of `method` with these
// parameters, in words; empty where they can.
std::string resume_mismatch(const nlohmann::json& state, const std::string& method, const nlohmann::json& parameters) {
    const std::string made_by = state.value("method", std::string());
    if (made_by != method) return "it was rendered by --method " + made_by + ", not " + method;
    const std::string differs = differing_setting(resumable(state.value("parameters", nlohmann::json::object())),
                                                  resumable(parameters));
    return differs.empty() ? std::string() : "it was rendered with " + differs;
}

// What --resume reads back (the EXR header's mrcs:passes): the passes, what made them, each pass's
// entry but for what the machine decides (its seconds, its rank), so that the file's bytes stay the
// same for any thread count and ranks.
ExrAttributes passes_attributes(const MethodEntry& method, const nlohmann::json& parameters,
                                nlohmann::json per_pass) {
    for (nlohmann::json& e : per_pass) {
        e.erase("seconds");
        e.erase("rank");
    }
    const nlohmann::json state = {{"passes", per_pass.size()}, {"method", method.name},
                                  {"parameters", parameters},  {"per_pass", per_pass}};
    return {{"passes", state.dump()}};
}

}  // namespace

RenderResult render_passes(const RenderSettings& settings, const RenderOutputs& out, RenderCache& cache,
                           const Ranks& ranks, const PassRender& render_pass) {
    RenderResult result;  // its stopwatch times the whole render
    const std::unique_ptr<Method> method = validate_render(settings, out);
    const MethodEntry& entry = method->entry();
    const bool budget = settings.time_budget > 0.0;
    const int most = budget && !settings.given.count("passes") ? kUnlimitedPasses : settings.passes;
    const nlohmann::json parameters = settings.to_json(*method);

    // The passes a file holds already.
    std::optional<PassSums> sums;
    nlohmann::json per_pass = nlohmann::json::array();
    int done = 0;
    if (!settings.resume.empty()) {
        const std::string& path = settings.resume;
        const ImageLayers file = read_layers(path);
        const auto state_text = file.attributes.find("passes");
        if (state_text == file.attributes.end())
            throw UsageError("--resume " + path + ": not a render of mrcs (its header has no mrcs:passes)");
        const nlohmann::json state = nlohmann::json::parse(state_text->second);
        const std::string mismatch = resume_mismatch(state, entry.name, parameters);
        if (!mismatch.empty()) throw UsageError("--resume " + path + ": " + mismatch);
        const glm::ivec2 size = image_size(settings, settings.width > 0 || settings.height > 0
                                                         ? std::nullopt
                                                         : gltf_image_size(settings.scene));
        if (size.x != file.width || size.y != file.height)
            throw UsageError("--resume " + path + ": it is " + std::to_string(file.width) + "x" +
                             std::to_string(file.height) + ", not " + std::to_string(size.x) + "x" +
                             std::to_string(size.y));
        done = state.at("passes").get<int>();
        per_pass = state.at("per_pass");
        if (ranks.root()) sums = PassSums::from_file(file, done, path);
        if (!budget && done >= most)
            throw UsageError("--resume " + path + ": it has " + std::to_string(done) + " passes; --passes " +
                             std::to_string(most) + " asks for no more");
    }
    const uint64_t last = static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) - static_cast<uint64_t>(most - 1);
    if (settings.seed > last) throw UsageError("--seed: the seeds of the passes, --seed + pass, pass the largest seed");
    for (const MethodFlag& f : entry.flags)
        if (f.pass_seed && settings.method_flags.given(f) && static_cast<uint64_t>(settings.method_flags.whole(f)) > last)
            throw UsageError("--" + f.name + ": the seeds of the passes, --" + f.name + " + pass, pass the largest seed");
    if (ranks.root() && convergence(settings).rfind("the clamped", 0) == 0 && settings.clamp_distance > 0.0)
        log_warning("--passes: the mean converges to " + convergence(settings));

    // The scene and the sky once, shared by the passes; each pass shoots its own VPLs and gather points.
    Timings timings;
    std::vector<std::string> reused;
    cache.scene(settings, timings, reused);
    cache.sky(settings, reused);
    RenderOutputs pass_out = out;
    pass_out.reference.clear();  // the mean is measured, not the pass
    pass_out.extra_report = nlohmann::json::object();
    pass_out.on_pass = nullptr;
    const Ranks& alone = ranks.size() > 1 ? Ranks::self() : ranks;  // a pass is one rank's
    // A watcher (--tev) sees this run's first pass fill in block by block, then the mean after each pass.
    RenderObserver* const observer = ranks.root() ? current_observer() : nullptr;

    std::optional<Reference> reference;
    nlohmann::json first;      // the report of this run's first pass: the run's, with its sums
    RenderResult last_own;     // the root's latest pass: its overlay, AOVs and extras
    ShadowRayCounts rays;      // this run's
    const int planned = most == kUnlimitedPasses ? 0 : most;
    const Stopwatch clock;
    for (;;) {
        const int round = std::min(ranks.size(), most - done);
        std::optional<PassImage> own;
        if (ranks.rank() < round) {
            RenderCache pass_cache = cache.sharing_scenes();
            const ObserverScope shown(first.is_null() ? observer : nullptr);
            RenderResult r = render_pass(pass_settings(settings, entry, done + ranks.rank()), pass_out, pass_cache, alone);
            own = PassImage{std::move(r.image), emission_of(r), std::move(r.report)};
            if (ranks.root()) last_own = std::move(r);
        }
        std::vector<PassImage> passes;
        if (ranks.size() == 1) {
            passes.push_back(std::move(*own));
        } else {
            for (const std::string& bytes : ranks.gather_strings(own ? pack(*own) : std::string()))
                if (!bytes.empty()) passes.push_back(unpack(bytes));
        }
        char more = 0;
        if (ranks.root()) {
            for (size_t k = 0; k < passes.size(); ++k) {
                PassImage& pass = passes[k];
                const int p = done + static_cast<int>(k);
                if (!sums) sums.emplace(pass.image.width, pass.image.height);
                sums->add(pass.image, pass.emission);
                if (first.is_null()) first = pass.report;
                timings += timings_of(pass.report["timings"]);
                const ShadowRayCounts r = rays_of(pass.report["shadow_rays"]);
                rays.rows += r.rows;
                rays.columns += r.columns;
                rays.compensation += r.compensation;
                nlohmann::json e = pass_entry(entry, p, static_cast<int>(k), pass.report);
                const Image mean = sums->mean();
                if (!out.reference.empty()) {
                    if (!reference)
                        reference = read_reference(out.reference, MeasureOptions{out.include_emitters, out.allow_nonfinite},
                                                   mean.width, mean.height);
                    const Image emission(mean.width, mean.height, sums->mean_emission());
                    const ErrorMetrics m = reference->measure(mean, &emission);
                    e["error"] = {{"relative_rmse", m.relative_rmse}, {"relmse", m.relmse}};
                }
                e["relative_standard_error"] = finite_or_null(sums->relative_standard_error());
                log_info(formatted("pass %d%s: %.2f s, relative standard error %s", p + 1,
                                   planned ? ("/" + std::to_string(planned)).c_str() : "", e["seconds"].get<double>(),
                                   e["relative_standard_error"].is_null()
                                       ? "(after two passes)"
                                       : formatted("%.3g%%", 100.0 * e["relative_standard_error"].get<double>()).c_str()));
                per_pass.push_back(e);
                if (observer) observer->image_done(mean, {});
                if (out.on_pass) out.on_pass(PassUpdate{p, planned, mean, per_pass.back()});
            }
            more = done + round < most && (!budget || clock.seconds() < settings.time_budget);
        }
        done += round;
        std::vector<char> go{more};
        ranks.broadcast(go);
        if (!go[0]) break;
    }
    if (!ranks.root()) {
        result.report = {{"ranks", ranks.size()}};
        return result;
    }

    result.image = sums->mean();
    const std::vector<Color> emission = sums->mean_emission();
    result.layers.push_back({"emission", 3, std::vector<float>(&emission[0][0], &emission[0][0] + 3 * emission.size())});
    for (ImageLayer& layer : last_own.layers)
        if (layer.name != "emission") result.layers.push_back(std::move(layer));  // the AOVs: the root's last pass's
    if (sums->count() > 1)
        for (ImageLayer& layer : sums->layers()) result.layers.push_back(std::move(layer));
    result.overlay = std::move(last_own.overlay);
    result.extras = std::move(last_own.extras);
    result.timings = timings;

    nlohmann::json& report = result.report;
    report = std::move(first);
    report["parameters"] = parameters;
    report["seed"] = settings.seed;
    ShadowRayCounts all;
    for (const nlohmann::json& e : per_pass) {
        const ShadowRayCounts r = rays_of(e["shadow_rays"]);
        all.rows += r.rows;
        all.columns += r.columns;
        all.compensation += r.compensation;
    }
    report["shadow_rays"] = all.to_json();  // of every pass in the image, a resumed file's too
    report["mrays_per_s"] = mrays_per_second(rays, timings);  // this run's
    const dvec3 mean = result.image.mean();
    report["mean_radiance"] = {mean.x, mean.y, mean.z};
    report.erase("error");
    if (reference) {
        const Image emission_image(result.image.width, result.image.height, emission);
        report["error"] = to_json(reference->measure(result.image, &emission_image));
        report["error"]["reference"] = out.reference;
        report["error"]["emitters_excluded"] = !out.include_emitters;
    }
    report["passes"] = {{"passes", sums->count()},
                        {"resumed_from", settings.resume.empty() ? nlohmann::json() : nlohmann::json(settings.resume)},
                        {"time_budget", budget ? nlohmann::json(settings.time_budget) : nlohmann::json()},
                        {"per_pass", per_pass},
                        {"relative_standard_error", finite_or_null(sums->relative_standard_error())},
                        {"converges_to", convergence(settings)},
                        {"notes", convergence_notes(settings)}};
    report.update(out.extra_report);
    result.exr_attributes = passes_attributes(entry, parameters, per_pass);
    if (observer) observer->image_done(result.image, result.layers);
    return result;
}

int resumable_passes(const RenderSettings& settings, const std::string& path) {
    try {
        const ExrAttributes attributes = read_exr_attributes(path);
        const auto text = attributes.find("passes");
        if (text == attributes.end()) return 0;
        const nlohmann::json state = nlohmann::json::parse(text->second);
        const std::unique_ptr<Method> method = make_method(settings, RenderOutputs{});
        if (!resume_mismatch(state, method->entry().name, settings.to_json(*method)).empty()) return 0;
        return state.at("passes").get<int>();
    } catch (const std::exception&) {
        return 0;  // no file, or not one of ours: nothing to continue
    }
}

nlohmann::json single_pass_entry(const Method& method, const nlohmann::json& report) {
    return pass_entry(method.entry(), 0, 0, report);
}

}  // namespace mrcs
