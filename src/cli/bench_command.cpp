#include "commands.h"

#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/image_io.h"
#include "mrcs/output_paths.h"
#include "mrcs/pipeline.h"
#include "mrcs/progress.h"
#include "mrcs/render_flags.h"
#include "mrcs/rng.h"
#include "mrcs/threading.h"

#include <tbb/parallel_for.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numeric>

namespace mrcs::cli {

namespace {

struct BenchArgs {
    std::string bench_case = "full";
    RenderArgs render;  // the scene, VPL, sky and resource flags
    double tile_fraction = 0.005;
    std::string json, reference;
};

void print_platform(const EmbreeInfo& e) {
    std::printf("cpu            %s\n", cpu_model().c_str());
    std::printf("embree         %s, config \"%s\", packets %d wide (native %d)\n", e.version.c_str(), e.config.c_str(),
                e.packet_width, e.native_width);
}

// The full render and a raw Embree loop over the very packets it traces (built ahead by the same
// function, at the same width, so that only the Embree calls are timed), interleaved chunk by chunk
// of VPLs, in alternating order: both are timed in the same seconds of the machine. Timed one
// after the other, on a host whose other tenants change the cores' speed, their ratio swung by
// 15% between runs. The chunks bound the packets' memory.
struct LoopTimes {
    double full_seconds = 0.0, raw_seconds = 0.0;
    uint64_t full_rays = 0, raw_rays = 0;
};

LoopTimes interleaved_loops(const RayTracer& tracer, const GatherPoints& g, const std::vector<Vpl>& vpls,
                            const ShadingOptions& shading, const Ranks& ranks) {
    const GatherPoints owned = select_tiles(g, ranks.owned(g.tiles()));  // the raw loop's share of this rank
    const float clamp2 = shading.clamp_distance * shading.clamp_distance;
    // The same chunks on every rank (the render is collective): about 2^17 packets (110 MB) of the whole image each.
    const size_t chunk = std::max<size_t>(1, (size_t(1) << 17) / std::max<size_t>(1, (g.size() + 15) / 16));
    LoopTimes times;
    Progress progress("full render and raw loop", ranks.root() ? (vpls.size() + chunk - 1) / chunk : 0);
    for (size_t v0 = 0, k = 0; v0 < vpls.size(); v0 += chunk, ++k) {
        const std::vector<Vpl> part(vpls.begin() + static_cast<std::ptrdiff_t>(v0),
                                    vpls.begin() + static_cast<std::ptrdiff_t>(std::min(vpls.size(), v0 + chunk)));
        std::vector<std::vector<ShadowPacket>> per_tile(owned.tiles());
        std::vector<uint64_t> tile_rays(owned.tiles(), 0);
        tbb::parallel_for(size_t(0), owned.tiles(), [&](size_t t) {
            PacketContributions contribution;
            ShadowPacket packet(tracer.packet_width());
            std::vector<uint32_t> points(owned.tile_begin[t + 1] - owned.tile_begin[t]);
            std::iota(points.begin(), points.end(), owned.tile_begin[t]);
            std::vector<PacketPoints> packets;
            for (uint32_t p0 = 0; p0 < points.size(); p0 += ShadowPacket::kLanes)
                packets.emplace_back(owned, points.data() + p0,
                                     std::min<uint32_t>(ShadowPacket::kLanes, static_cast<uint32_t>(points.size()) - p0));
            for (const Vpl& vpl : part)
                for (const PacketPoints& lanes : packets) {
                    const int active = build_shadow_packet(tracer, lanes, vpl, clamp2, packet, contribution);
                    if (active == 0) continue;
                    tile_rays[t] += active;
                    per_tile[t].push_back(packet);
                }
        });
        auto full = [&] {
            Stopwatch timed;
            times.full_rays += render_full(tracer, g, part, shading, false, ranks).shadow_rays;
            times.full_seconds += timed.seconds();
        };
        auto raw = [&] {
            Stopwatch timed;
            tbb::parallel_for(size_t(0), owned.tiles(), [&](size_t t) {
                for (ShadowPacket& p : per_tile[t]) tracer.occluded(p);
            });
            times.raw_seconds += timed.seconds();
        };
        if (k % 2 == 0) full(), raw();
        else raw(), full();
        for (uint64_t r : tile_rays) times.raw_rays += r;
        progress.advance();
    }
    times.raw_seconds = ranks.max(times.raw_seconds);  // each rank over its own tiles, until the slowest is done
    times.raw_rays = ranks.sum(times.raw_rays);
    return times;
}

// MRCS's error where the full render is known: the sampled tiles' pixels that see no emitter
// (docs/DESIGN.md section 5), on the VPL light alone.
ErrorMetrics error_on_tiles(const GatherPoints& g, const GatherPoints& sample, const Image& test,
                            const std::vector<dvec3>& full) {
    std::vector<Color> test_pixels, full_pixels;
    std::vector<bool> seen(test.pixels.size(), false);
    for (uint32_t p : sample.pixel)
        if (!seen[p] && is_black(g.emission[p])) {
            seen[p] = true;
            test_pixels.push_back(test.pixels[p]);
            full_pixels.push_back(Color(full[p]));
        }
    Image test_image(static_cast<int>(test_pixels.size()), 1), full_image(static_cast<int>(full_pixels.size()), 1);
    test_image.pixels = std::move(test_pixels);
    full_image.pixels = std::move(full_pixels);
    return compare_images(test_image, full_image);
}

PreparedInput prepare_bench(const BenchArgs& args, const Method& method) {
    RenderCache cache;
    return prepare(
        args.render.settings, true,
        [&](const Scene& scene, const ImageCamera& camera) {
            check_render_resources(scene, camera, args.render.settings, method, RenderOutputs{});
        },
        cache, Ranks::world());
}

// What both cases start from: the case's method, and the scene, its VPLs and gather points as a
// render with that method prepares them.
struct BenchSetup {
    ThreadScope threads;
    std::unique_ptr<Method> method;
    PreparedInput in;

    explicit BenchSetup(const BenchArgs& args)
        : threads(args.render.threads), method(validate_render(args.render.settings, RenderOutputs{})), in(prepare_bench(args, *method)) {}
    const LoadedScene& scene() const { return *in.scene; }
    const GatherPoints& gather() const { return *in.gather; }
    const std::vector<Vpl>& vpls() const { return in.vpls->vpls; }
};

// MRCS at the paper's scale against the full render of the same VPLs, the latter timed on a
// random sample of tiles and extrapolated by gather points.
int run_mrcs_bench(const BenchArgs& args) {
    const BenchSetup setup(args);
    const auto& [threads, method, in] = setup;
    const GatherPoints& g = setup.gather();
    const Ranks& ranks = in.ranks;
    if (ranks.root())
        std::fprintf(stderr, "bench: MRCS over %zu gather points and %zu VPLs...\n", g.size(), setup.vpls().size());
    const MethodResult m = method->render(in, RenderOutputs{});
    const Timings& t = m.timings;
    const double mrcs_seconds = t.rows + t.clustering + t.columns;

    Rng rng(hash_key(args.render.settings.seed, 0xbe7c));
    std::vector<size_t> tiles;
    for (size_t t = 0; t < g.tiles(); ++t)
        if (rng.uniform_double() < args.tile_fraction) tiles.push_back(t);
    const GatherPoints sample = select_tiles(g, tiles);
    if (ranks.root())
        std::fprintf(stderr, "bench: full render of %zu sampled tiles (%zu gather points)...\n", tiles.size(),
                     sample.size());
    Stopwatch full_time;
    const FullRenderResult full =
        render_full(*setup.scene().tracer, sample, setup.vpls(), ShadingOptions{in.clamp}, true, ranks);
    const double scale = static_cast<double>(g.size()) / static_cast<double>(sample.size());
    const double full_seconds = full_time.seconds() * scale, full_rays = full.shadow_rays * scale;
    if (!ranks.root()) return 0;
    const ErrorMetrics sampled = error_on_tiles(g, sample, m.image, full.radiance);
    nlohmann::json whole;  // against a ground truth of the whole image, when one is given
    if (!args.reference.empty()) {
        const Reference reference = read_reference(args.reference, MeasureOptions{}, in.width(), in.height());
        const Image emission(in.width(), in.height(), m.emission);
        whole = to_json(reference.measure(m.image, &emission));
        whole["reference"] = args.reference;
    }

    const nlohmann::json parameters = args.render.settings.to_json(*method);
    nlohmann::json j = {
        {"case", "mrcs"},
        {"scene", args.render.settings.scene},
        {"triangles", setup.scene().scene.triangles.size()},
        {"width", in.width()},
        {"height", in.height()},
        {"gather_points", g.size()},
        {"vpls", setup.vpls().size()},
        {"ranks", ranks.size()},
        {"threads", threads.threads()},
        {"parameters", parameters},
        {"mrcs", {{"rows_seconds", t.rows},
                  {"clustering_seconds", t.clustering},
                  {"columns_seconds", t.columns},
                  {"seconds", mrcs_seconds},
                  {"row_rays", m.rays.rows},
                  {"column_rays", m.rays.columns},
                  {"clustering_fraction", t.clustering / mrcs_seconds}}},
        {"full_render", {{"sampled_tiles", tiles.size()},
                         {"sampled_gather_points", sample.size()},
                         {"sample_seconds", full_time.seconds()},
                         {"extrapolated_seconds", full_seconds},
                         {"extrapolated_rays", full_rays}}},
        {"speedup", full_seconds / mrcs_seconds},
        {"error_on_sampled_tiles", to_json(sampled)},
    };
    j.update(platform_json(setup.scene().tracer->embree()));
    if (!whole.is_null()) j["error"] = whole;
    std::printf("scene          %s (%zu triangles), %dx%d = %zu gather points, %zu VPLs, %d ranks x %d threads\n",
                args.render.settings.scene.c_str(), setup.scene().scene.triangles.size(), in.width(), in.height(), g.size(),
                setup.vpls().size(), ranks.size(), threads.threads());
    print_platform(setup.scene().tracer->embree());
    std::printf("MRCS           %d rows (%s), %d columns: rows %.2f s (%.4g rays), clustering %.2f s, columns %.2f s "
                "(%.4g rays), total %.2f s\n", parameters["rows"].get<int>(),
                parameters["row-estimator"].get<std::string>().c_str(), parameters["columns"].get<int>(), t.rows,
                static_cast<double>(m.rays.rows), t.clustering, t.columns, static_cast<double>(m.rays.columns),
                mrcs_seconds);
    std::printf("clustering     %.1f%% of the MRCS time\n", 100.0 * t.clustering / mrcs_seconds);
    std::printf("full render    %.0f s extrapolated from %zu of %zu tiles (%.2f s, %.4g rays in all)\n", full_seconds,
                tiles.size(), g.tiles(), full_time.seconds(), full_rays);
    std::printf("speed-up       %.1fx\n", full_seconds / mrcs_seconds);
    std::printf("error          relative RMSE %.3f%% on the %zu sampled tiles' pixels that see no emitter\n",
                100.0 * sampled.relative_rmse, sampled.pixels_compared);
    if (!whole.is_null())
        std::printf("               %.3f%% over the whole image against %s\n",
                    100.0 * whole["relative_rmse"].get<double>(), args.reference.c_str());
    if (!args.json.empty()) write_json(args.json, j);
    return 0;
}

int run_full_bench(const BenchArgs& args) {
    const BenchSetup setup(args);
    const auto& [threads, method, in] = setup;
    const GatherPoints& g = setup.gather();
    const ShadingOptions shading{in.clamp};
    const Ranks& ranks = in.ranks;
    if (ranks.root())
        std::fprintf(stderr, "bench: full render of %zu gather points x %zu VPLs, and the raw Embree loop over its packets...\n",
                     g.size(), setup.vpls().size());
    const int width = setup.scene().tracer->packet_width();
    const LoopTimes t = interleaved_loops(*setup.scene().tracer, g, setup.vpls(), shading, ranks);
    if (t.raw_rays != t.full_rays) throw Error("internal: the raw loop traced other rays than the render");

    const double full_mrays = t.full_rays / t.full_seconds * 1e-6, raw_mrays = t.raw_rays / t.raw_seconds * 1e-6;
    nlohmann::json j = {
        {"case", "full"},
        {"scene", args.render.settings.scene},
        {"triangles", setup.scene().scene.triangles.size()},
        {"width", in.width()},
        {"height", in.height()},
        {"spp", args.render.settings.spp},
        {"parameters", args.render.settings.to_json(*method)},
        {"vpls", setup.vpls().size()},
        {"ranks", ranks.size()},
        {"threads", threads.threads()},
        {"shadow_rays", t.full_rays},
        {"full_render", {{"seconds", t.full_seconds}, {"mrays_per_s", full_mrays}}},
        {"raw_embree", {{"seconds", t.raw_seconds}, {"mrays_per_s", raw_mrays}, {"call", "rtcOccluded" + std::to_string(width)}}},
        {"fraction_of_raw", full_mrays / raw_mrays},
        {"timings", in.timings.to_json()},
    };
    j.update(platform_json(setup.scene().tracer->embree()));
    std::printf("scene          %s (%zu triangles), %dx%d, spp %d, %zu VPLs, %d ranks x %d threads\n",
                args.render.settings.scene.c_str(), setup.scene().scene.triangles.size(), in.width(), in.height(),
                args.render.settings.spp, setup.vpls().size(), ranks.size(), threads.threads());
    print_platform(setup.scene().tracer->embree());
    std::printf("shadow rays    %.4g\n", static_cast<double>(t.full_rays));
    std::printf("full render    %8.3f s  %7.2f Mrays/s\n", t.full_seconds, full_mrays);
    std::printf("raw Embree     %8.3f s  %7.2f Mrays/s  (rtcOccluded%d, coherent, same packets, interleaved)\n",
                t.raw_seconds, raw_mrays, width);
    std::printf("full / raw     %7.1f%%\n", 100.0 * full_mrays / raw_mrays);
    if (!args.json.empty() && ranks.root()) write_json(args.json, j);
    return 0;
}

}  // namespace

Action add_bench_command(CLI::App& app) {
    auto args = std::make_shared<BenchArgs>();
    args->render.settings.scene = "scenes/stress.gltf";
    app.add_option("--case", args->bench_case,
                   "full: full-render throughput against a raw Embree loop over the same packets at the same width "
                   "(default size 192x192, 32 area samples); mrcs: MRCS at the paper's scale (default 1920x1440 "
                   "pixels = about 1.9M gather points, 700 area samples = about 105k VPLs, 300 rows, 900 columns) against the full "
                   "render timed on a sample of tiles (default: full)")
        ->check(CLI::IsMember({"full", "mrcs"}).description(""))->type_name("full|mrcs");
    add_settings(app, args->render, {SettingGroup::Scene, SettingGroup::Run, SettingGroup::Vpls, SettingGroup::Sky});
    app.get_option("scene")->required(false)->default_str(args->render.settings.scene);
    add_method_flags(app, args->render.settings, {"full", "mrcs"}, "--case ");
    with_check(app.add_option("--tile-fraction", args->tile_fraction,
                              "--case mrcs: fraction of tiles on which the full render is timed (default: 0.005)"),
               finite_range(1e-6, 1.0));
    app.add_option("--json", args->json, "also write the numbers as JSON")->type_name("FILE.json");
    app.add_option("--reference", args->reference,
                   "--case mrcs: the full render of the same settings (e.g. from mpirun ... mrcs render --method "
                   "full), to measure MRCS's error over the whole image besides the sampled tiles")
        ->check(CLI::Validator(CLI::ExistingFile).description(""))->type_name("FILE.exr");
    return [args, &app] {
        const bool mrcs_case = args->bench_case == "mrcs";
        args->render.settings.method = args->bench_case;  // each case renders with the method of its name
        // Each case's own default size, unless given on the command line.
        if (app.count("--width") == 0 && app.count("--height") == 0) {
            args->render.settings.width = mrcs_case ? 1920 : 192;
            args->render.settings.height = mrcs_case ? 1440 : 192;
        }
        if (app.count("--area-samples") == 0) args->render.settings.vpl.area_samples = mrcs_case ? 700 : 32;
        if (!args->json.empty()) check_output_path("--json", args->json, OutputKind::Json);
        return mrcs_case ? run_mrcs_bench(*args) : run_full_bench(*args);
    };
}

}  // namespace mrcs::cli
