#include "mrcs/methods/lightslice_method.h"

#include "mrcs/lightslice.h"
#include "mrcs/methods/mrcs_method.h"
#include "mrcs/overlay.h"

#include <algorithm>

namespace mrcs {

namespace {

const MethodFlag kSlices{"slices", "S: slices of nearby gather points (position and normal), one row each", "256",
                         whole_range(1, 1 << 20)};
const MethodFlag kNeighbours{"slice-neighbours",
                             "k: nearest slices whose rows join a slice's own to refine its clusters", "8",
                             whole_range(0, 1 << 20)};
const MethodFlag kSliceColumns{"slice-columns",
                               "c_s: clusters per slice after refinement, one representative each (default 2c; "
                               "at most c: no refinement)",
                               "", whole_range(1, 1 << 26)};
const MethodFlag kOverlaySlice{"overlay-slice", "the slice whose representatives --overlay rings", "0",
                               whole_range(0, 1 << 20)};

// {min, median, max} of a list of counts.
nlohmann::json spread(std::vector<size_t> values) {
    if (values.empty()) return nullptr;
    std::sort(values.begin(), values.end());
    return {{"min", values.front()}, {"median", values[values.size() / 2]}, {"max", values.back()}};
}

class LightSliceMethod final : public Method {
public:
    explicit LightSliceMethod(const RenderSettings& s) : Method(lightslice_method()) {
        const MethodFlagValues& f = s.method_flags;
        o_.slices = static_cast<int>(f.whole(kSlices));
        o_.neighbours = static_cast<int>(f.whole(kNeighbours));
        o_.clustering = clustering_options(s);
        o_.slice_columns = f.given(kSliceColumns) ? static_cast<int>(f.whole(kSliceColumns)) : 2 * o_.clustering.columns;
        const RowChoice rows = row_choice(s);
        o_.estimator = rows.estimator;
        o_.block_samples = rows.block_samples;
        o_.seed = mrcs_seed(s);
        seeds_ = seed_count(s);
        overlay_slice_ = static_cast<int>(f.whole(kOverlaySlice));
        if (overlay_slice_ >= o_.slices)
            throw Error("--overlay-slice " + std::to_string(overlay_slice_) + " is not one of the " +
                        std::to_string(o_.slices) + " slices");
    }

    nlohmann::json parameters() const override {
        nlohmann::json p = shared_parameters(o_.clustering, {o_.estimator, o_.block_samples}, o_.seed);
        p["slices"] = o_.slices;
        p["slice-neighbours"] = o_.neighbours;
        p["slice-columns"] = o_.slice_columns;
        return p;
    }

    void add_memory(const RunSize& size, MemoryEstimate& memory) const override {
        const double rows = o_.slices, vpls = size.vpls, local_rows = 3.0 * (o_.neighbours + 1);
        // R (3S x n floats) and its row-major copy, with its norms, clusters and sort entries; per
        // thread a slice's local matrix, its norms, weights and clusters; per gather point its 6-D
        // point and slice.
        memory.add("reduced matrix R",
                   2.0 * 3.0 * rows * vpls * sizeof(float) + vpls * 32.0 +
                       size.threads * (local_rows * sizeof(float) + 2.0 * sizeof(double) + sizeof(uint32_t)) * vpls +
                       size.pixels * (6.0 * sizeof(float) + 2.0 * sizeof(uint32_t)),
                   "--slices, --slice-neighbours, " + std::string(kVplFlags));
        memory.add("representatives", rows * o_.slice_columns * (sizeof(Vpl) + sizeof(Representative)),
                   "--slices, --slice-columns");
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs& out) const override {
        MethodResult result;
        LightSliceResult r = run(in, o_.seed, true);
        result.timings.rows = r.rows_seconds;
        result.timings.clustering = r.clustering_seconds + r.refinement_seconds;
        result.timings.columns = r.columns_seconds;
        result.rays.rows = r.matrix.shadow_rays;
        result.rays.columns = r.render.shadow_rays;
        finish_vpl_render(in, light_sets(r.scaled_vpls), r.slicing.slice_of_point, r.render.radiance, result);
        std::vector<uint32_t> marked;
        for (const Representative& rep : r.representatives[overlay_slice_]) marked.push_back(rep.column);
        const GatherPoints& g = *in.gather;
        std::vector<int32_t> regions(static_cast<size_t>(g.width) * g.height, -1);
        for (size_t p = 0; p < regions.size(); ++p)
            if (g.pixel_count[p] > 0) regions[p] = static_cast<int32_t>(r.slicing.slice_of_point[g.pixel_first[p]]);
        result.extras[kMarkedExtra] = std::move(marked);
        result.extras[kRegionsExtra] = std::move(regions);
        std::vector<size_t> sizes;
        for (const std::vector<uint32_t>& points : r.slicing.points) sizes.push_back(points.size());
        std::vector<size_t> row_sizes;
        for (const std::vector<uint32_t>& points : r.row_points) row_sizes.push_back(points.size());
        result.report["lightslice"] = {{"slices", r.slicing.points.size()},
                                       {"gather_points_per_slice", spread(sizes)},
                                       {"clusters_per_slice", spread(r.slice_clusters)},
                                       {"global_clusters", r.clustering.clusters.size()},
                                       {"dropped_columns", r.clustering.dropped_columns},
                                       {"row_points_per_slice", spread(row_sizes)},
                                       {"rows_seconds", r.rows_seconds},
                                       {"clustering_seconds", r.clustering_seconds},
                                       {"refinement_seconds", r.refinement_seconds}};
        if (seeds_ > 1) {
            result.report["seeds"] = seed_study(in, out, o_.seed, seeds_, result.image,
                                                [&](uint64_t seed) { return run(in, seed, false).render.radiance; });
            result.measured = true;
        }
        return result;
    }

private:
    LightSliceResult run(const PreparedInput& in, uint64_t seed, bool show_progress) const {
        LightSliceOptions o = o_;
        o.seed = seed;
        return render_lightslice(*in.scene->tracer, *in.gather, in.vpls->vpls, o, in.clamp, in.scene->diagonal,
                                 show_progress, in.ranks);
    }

    LightSliceOptions o_;
    int seeds_ = 1;
    int overlay_slice_ = 0;
};

}  // namespace

const MethodEntry& lightslice_method() {
    static const MethodEntry entry{
        "lightslice",
        "LightSlice (Ou and Pellacini 2011): MRCS on one row per slice of nearby gather points, the clusters "
        "refined per slice on its nearest slices' rows, each slice shaded by its own representatives",
        MethodInput::Vpls,
        {kSlices, kNeighbours, kSliceColumns, columns_flag(), phase1_flag(), phase1_method_flag(), row_estimator_flag(),
         block_samples_flag(), mrcs_seed_flag(), seeds_flag(), kOverlaySlice},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<LightSliceMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
