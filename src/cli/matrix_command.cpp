#include "commands.h"

#include "mrcs/npy.h"
#include "mrcs/prepare.h"
#include "mrcs/progress.h"
#include "mrcs/render_flags.h"
#include "mrcs/resource_guard.h"
#include "mrcs/row_sampling.h"
#include "mrcs/threading.h"

#include <tbb/parallel_for.h>

#include <cstdio>
#include <memory>

namespace mrcs::cli {

namespace {

struct MatrixArgs {
    RenderSettings settings;
    int threads = 0;
    std::string out;
    double max_bytes = 2.0 * (1ull << 30);
};

constexpr size_t kChunk = 256;  // pixels of A computed and written at a time

int run_matrix(const MatrixArgs& args) {
    ThreadScope threads(args.threads);
    // A is streamed to the file in chunks; the guard covers what is held in memory.
    const auto check = [&](const Scene& scene, const ImageCamera& camera) {
        const VplOptions vpl_options = args.settings.vpl_options();
        const double vpl_bound = vpl_count_bound(scene, vpl_options, args.settings.has_sky());
        MemoryEstimate memory;
        memory.add("VPLs", vpl_memory(vpl_bound, vpl_options, active_threads()), kVplFlags);
        memory.add("gather points", gather_memory(camera.width(), camera.height(), args.settings.spp), kGatherFlags);
        memory.add("rows of A in flight", static_cast<double>(kChunk) * 3 * vpl_bound * sizeof(float), kVplFlags);
        check_resources(vpl_bound, memory, args.settings.limits);
    };
    RenderCache cache;
    const PreparedInput in = prepare(args.settings, true, check, cache, Ranks::self());
    const VplSet& vpls = *in.vpls;
    const GatherPoints& g = *in.gather;
    const RayTracer& tracer = *in.scene->tracer;
    const size_t pixels = static_cast<size_t>(in.width()) * in.height();
    const size_t n = vpls.vpls.size();
    const double bytes = static_cast<double>(pixels) * n * 3 * sizeof(float);
    if (bytes > args.max_bytes)
        throw Error("A would be " + std::to_string(pixels) + " pixels x " + std::to_string(n) + " VPLs x 3 = " +
                    std::to_string(static_cast<uint64_t>(bytes)) + " bytes, over --max-matrix-bytes " +
                    std::to_string(static_cast<uint64_t>(args.max_bytes)) +
                    "; lower --width/--height or the VPL count, or raise the limit");
    const float clamp = in.clamp;
    Progress progress("matrix", (pixels + kChunk - 1) / kChunk);
    uint64_t rays = 0;
    write_npy(args.out, {pixels, n, 3}, [&](const auto& sink) {
        std::vector<float> chunk(kChunk * 3 * n);
        std::vector<uint64_t> chunk_rays(kChunk);
        for (size_t p0 = 0; p0 < pixels; p0 += kChunk) {
            const size_t count = std::min(kChunk, pixels - p0);
            tbb::parallel_for(size_t(0), count, [&](size_t k) {
                chunk_rays[k] = pixel_row(tracer, g, static_cast<uint32_t>(p0 + k), vpls.vpls, clamp * clamp,
                                          &chunk[k * 3 * n]);
            });
            for (size_t k = 0; k < count; ++k) rays += chunk_rays[k];
            sink(chunk.data(), count * 3 * n);
            progress.advance();
        }
    });
    std::printf("wrote %s: A as %zu pixels x %zu VPLs x RGB (float32, %.1f MB), %.4g shadow rays\n", args.out.c_str(),
                pixels, n, bytes * 1e-6, static_cast<double>(rays));
    return 0;
}

}  // namespace

Action add_matrix_command(CLI::App& app) {
    auto args = std::make_shared<MatrixArgs>();
    add_scene_flags(app, args->settings, args->threads);
    app.add_option("--out", args->out, "the .npy file to write: A[pixel, vpl, channel], pixel = y * width + x")->required();
    add_vpl_flags(app, args->settings);
    add_resource_flags(app, args->settings.limits);
    app.add_option("--max-matrix-bytes", args->max_bytes, "refuse to write a larger A (bytes)")
        ->check(validator(finite_range(1.0, 1e18)))->capture_default_str();
    return [args] { return run_matrix(*args); };
}

}  // namespace mrcs::cli
