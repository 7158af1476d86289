#include "mrcs/matrix.h"

#include "mrcs/progress.h"
#include "mrcs/render_flags.h"
#include "mrcs/resource_guard.h"
#include "mrcs/row_sampling.h"
#include "mrcs/threading.h"

#include <tbb/parallel_for.h>

#include <vector>

namespace mrcs {

namespace {
constexpr size_t kChunk = 256;  // pixels of A computed at a time
}  // namespace

void add_matrix_flags(CLI::App& app, RenderArgs& args) {
    add_settings(app, args, {SettingGroup::Scene, SettingGroup::Run, SettingGroup::Matrix, SettingGroup::Vpls,
                             SettingGroup::Sky});
}

PreparedMatrix prepare_matrix(const RenderArgs& args, RenderCache& cache) {
    // A goes out in chunks; the guard covers what is held in memory.
    const auto check = [&](const Scene& scene, const ImageCamera& camera) {
        const VplOptions vpl_options = args.settings.vpl_options();
        const double vpl_bound = vpl_count_bound(scene, vpl_options, args.settings.has_sky());
        MemoryEstimate memory;
        memory.add("VPLs", vpl_memory(vpl_bound, vpl_options, active_threads()), kVplFlags);
        memory.add("gather points", gather_memory(camera.width(), camera.height(), args.settings.spp, args.settings.edge_spp), kGatherFlags);
        memory.add("rows of A in flight", static_cast<double>(kChunk) * 3 * vpl_bound * sizeof(float), kVplFlags);
        check_resources(vpl_bound, memory, args.settings.limits);
    };
    PreparedMatrix m{prepare(args.settings, true, check, cache, Ranks::self()), 0, 0};
    m.pixels = static_cast<size_t>(m.input.width()) * m.input.height();
    m.vpls = m.input.vpls->vpls.size();
    const double bytes = static_cast<double>(m.pixels) * m.vpls * 3 * sizeof(float);
    const double max_bytes = args.settings.limits.max_matrix_bytes;
    if (bytes > max_bytes)
        throw Error("A would be " + std::to_string(m.pixels) + " pixels x " + std::to_string(m.vpls) + " VPLs x 3 = " +
                    std::to_string(static_cast<uint64_t>(bytes)) + " bytes, over --max-matrix-bytes " +
                    std::to_string(static_cast<uint64_t>(max_bytes)) +
                    "; lower --width/--height or the VPL count, or raise the limit");
    return m;
}

uint64_t compute_matrix(const PreparedMatrix& m, const std::function<void(const float*, size_t)>& sink) {
    const PreparedInput& in = m.input;
    const std::vector<Vpl>& vpls = in.vpls->vpls;
    const size_t n = m.vpls;
    const float clamp = in.clamp;
    Progress progress("matrix", (m.pixels + kChunk - 1) / kChunk);
    uint64_t rays = 0;
    std::vector<float> chunk(kChunk * 3 * n);
    std::vector<uint64_t> chunk_rays(kChunk);
    for (size_t p0 = 0; p0 < m.pixels; p0 += kChunk) {
        const size_t count = std::min(kChunk, m.pixels - p0);
        tbb::parallel_for(size_t(0), count, [&](size_t k) {
            chunk_rays[k] = pixel_row(*in.scene->tracer, *in.gather, static_cast<uint32_t>(p0 + k), vpls, clamp * clamp,
                                      &chunk[k * 3 * n]);
        });
        for (size_t k = 0; k < count; ++k) rays += chunk_rays[k];
        sink(chunk.data(), count * 3 * n);
        progress.advance();
    }
    return rays;
}

}  // namespace mrcs
