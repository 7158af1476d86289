#include "mrcs/methods/mrcs_method.h"

#include "mrcs/common.h"
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/image_io.h"
#include "mrcs/mrcs.h"
#include "mrcs/npy.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace mrcs {

const MethodFlag& columns_flag() {
    static const MethodFlag flag{"columns",
                                 "clusters c, one scaled representative VPL each; --method random: VPLs drawn", "900",
                                 whole_range(1, 1 << 26)};
    return flag;
}

const MethodFlag& mrcs_seed_flag() {
    static const MethodFlag flag{"mrcs-seed",
                                 "seed of MRCS's and random's own choices (row pixels, centres, projections, "
                                 "representatives, drawn VPLs); default --seed",
                                 "", whole_range(0, std::numeric_limits<int64_t>::max())};
    return flag;
}

uint64_t mrcs_seed(const RenderSettings& s) {
    return s.method_flags.given(mrcs_seed_flag()) ? static_cast<uint64_t>(s.method_flags.whole(mrcs_seed_flag()))
                                                  : s.seed;
}

namespace {

const MethodFlag kRows{"rows", "rows r, one per near-square pixel block", "300", whole_range(1, 1 << 20)};
const MethodFlag kPhase1{"phase1", "clusters made by phase 1 (default round(2c/3)); phase 2 splits up to c", "",
                         whole_range(0, 1 << 26)};
const std::map<std::string, Phase1Method> kPhase1Methods = {
    {"sampling", Phase1Method::Sampling}, {"farthest", Phase1Method::Farthest}, {"uniform", Phase1Method::Uniform}};
const MethodFlag kPhase1Method{"phase1-method",
                               "phase 1: sampling (the paper), farthest (the report) or uniform (the report's "
                               "simplified one)",
                               "sampling", one_of({"sampling", "farthest", "uniform"})};
const std::map<std::string, RowEstimator> kRowEstimators = {{"point", RowEstimator::Point},
                                                            {"block", RowEstimator::Block}};
const MethodFlag kRowEstimator{"row-estimator",
                               "rows: point (one random pixel per block, the paper) or block (mean of "
                               "--block-samples pixels)",
                               "point", one_of({"point", "block"})};
// "all" (every pixel of the block) or a count.
const MethodFlag kBlockSamples{
    "block-samples", "block estimator: stratified pixels averaged per block, or 'all' for every pixel", "4",
    FlagCheck{[](std::string& value) -> std::string {
                  if (value == "all") return {};
                  if (!whole_range(1, 1 << 20).check(value).empty())
                      return "'" + value + "' is neither a whole number in [1, 1048576] nor 'all'";
                  return {};
              },
              "K|all"}};
const MethodFlag kSeeds{"seeds",
                        "render K estimates (mrcs seeds S..S+K-1) on the same VPLs and report the relative RMSE "
                        "of each against the full render (or --reference), with mean and std",
                        "1", whole_range(1, 100000), true};

const char* phase1_name(Phase1Method m) {
    return m == Phase1Method::Farthest ? "farthest" : m == Phase1Method::Uniform ? "uniform" : "sampling";
}

// Where the representatives lie: by the material of their surface, and by level.
nlohmann::json representative_summary(const Scene& scene, const std::vector<Vpl>& vpls, const MrcsResult& m) {
    std::map<std::string, int> by_material;
    std::vector<int> by_level;
    for (const Representative& r : m.representatives) {
        const Vpl& v = vpls[r.column];
        const std::string name = v.kind == Vpl::Kind::Directional ? "(sun)"
                                 : v.triangle == Vpl::kNoTriangle ? "(punctual light)"
                                                                  : scene.materials[scene.triangle_material[v.triangle]].name;
        ++by_material[name];
        if (by_level.size() <= v.level) by_level.resize(v.level + 1, 0);
        ++by_level[v.level];
    }
    return {{"per_material", by_material}, {"per_level", by_level}};
}

// --rows-out and --clusters-out.
void write_mrcs_data(const RenderOutputs& out, const MrcsResult& m) {
    if (!out.rows_out.empty()) {
        const Eigen::MatrixXf& R = m.matrix.R;
        // R as (blocks x VPLs x RGB), the layout of A.
        const size_t blocks = static_cast<size_t>(R.rows() / 3), n = static_cast<size_t>(R.cols());
        write_npy(out.rows_out, {blocks, n, 3}, [&](const auto& sink) {
            std::vector<float> row(3 * n);
            for (size_t b = 0; b < blocks; ++b) {
                for (size_t j = 0; j < n; ++j)
                    for (int c = 0; c < 3; ++c) row[3 * j + c] = R(3 * b + c, j);
                sink(row.data(), row.size());
            }
        });
    }
    if (!out.clusters_out.empty()) {
        std::vector<int64_t> cluster_of(m.norms.size(), -1);
        for (size_t k = 0; k < m.clustering.clusters.size(); ++k)
            for (uint32_t j : m.clustering.clusters[k]) cluster_of[j] = static_cast<int64_t>(k);
        nlohmann::json reps = nlohmann::json::array();
        for (const Representative& r : m.representatives)
            reps.push_back({{"vpl", r.column}, {"cluster", cluster_of[r.column]}, {"scale", r.scale}});
        write_json(out.clusters_out, {{"cluster_of_vpl", cluster_of},
                                      {"representatives", reps},
                                      {"row_pixels", m.matrix.pixels},
                                      {"column_norms", m.norms}});
    }
}

// K independent MRCS estimates on the same VPLs (mrcs seeds S..S+K-1, the first already rendered
// as `first`), each against the reference. The image is the root's; the other ranks only help render.
nlohmann::json seed_study(const RenderOutputs& out, const PreparedInput& in, const MrcsOptions& options, int seeds,
                          const Image& first) {
    const GatherPoints& g = *in.gather;
    const std::vector<Vpl>& vpls = in.vpls->vpls;
    const Ranks& ranks = in.ranks;
    Stopwatch time;
    Reference reference;
    if (out.reference.empty()) {
        const FullRenderResult full = render_full(*in.scene->tracer, g, vpls, ShadingOptions{in.clamp}, true, ranks);
        if (ranks.root()) reference.image = to_image(g.width, g.height, full.radiance, &g.emission);
        if (!out.include_emitters) {
            reference.emission = Image(g.width, g.height);
            reference.emission->pixels = g.emission;
        }
    } else if (ranks.root()) {
        reference = read_reference(out.reference, out.include_emitters, g.width, g.height);
    }
    std::vector<double> errors;
    if (ranks.root()) errors.push_back(compare_images(first, reference.image, reference.mask()).relative_rmse);
    std::vector<uint64_t> used{options.seed};
    for (int k = 1; k < seeds; ++k) {
        MrcsOptions o = options;
        o.seed = options.seed + static_cast<uint64_t>(k);
        const MrcsResult m = render_mrcs(*in.scene->tracer, g, vpls, o, in.clamp, false, ranks);
        if (ranks.root())
            errors.push_back(compare_images(to_image(g.width, g.height, m.render.radiance, &g.emission),
                                            reference.image, reference.mask())
                                 .relative_rmse);
        used.push_back(o.seed);
    }
    if (!ranks.root()) return nullptr;
    double mean = 0.0, var = 0.0;
    for (double e : errors) mean += e / errors.size();
    for (double e : errors) var += (e - mean) * (e - mean) / std::max<size_t>(1, errors.size() - 1);
    std::printf("relative RMSE over %d MRCS seeds: %.4f +- %.4f\n", seeds, mean, std::sqrt(var));
    return {{"mrcs_seeds", used}, {"relative_rmse", errors}, {"mean", mean}, {"std", std::sqrt(var)},
            {"seconds", time.seconds()}};
}

class MrcsMethod final : public Method {
public:
    explicit MrcsMethod(const RenderSettings& s) : Method(mrcs_method()) {
        const MethodFlagValues& f = s.method_flags;
        o_.rows.rows = static_cast<int>(f.whole(kRows));
        o_.rows.estimator = kRowEstimators.at(f.text(kRowEstimator));
        o_.rows.block_samples = f.text(kBlockSamples) == "all" ? 0 : static_cast<int>(f.whole(kBlockSamples));
        o_.clustering.columns = static_cast<int>(f.whole(columns_flag()));
        o_.clustering.phase1 = f.given(kPhase1) ? static_cast<int>(f.whole(kPhase1)) : -1;
        o_.clustering.phase1_method = kPhase1Methods.at(f.text(kPhase1Method));
        o_.seed = mrcs_seed(s);
        seeds_ = static_cast<int>(f.whole(kSeeds));
        if (s.bias_compensation && seeds_ > 1)
            throw Error("--seeds does not take --bias-compensation: the seeds' estimates are measured without it");
    }

    nlohmann::json parameters() const override {
        const int k = o_.rows.block_samples;
        return {{"columns", o_.clustering.columns},
                {"mrcs-seed", o_.seed},
                {"rows", o_.rows.rows},
                {"phase1", o_.clustering.phase1_clusters()},
                {"phase1-method", phase1_name(o_.clustering.phase1_method)},
                {"row-estimator", o_.rows.estimator == RowEstimator::Block ? "block" : "point"},
                {"block-samples", k == 0 ? nlohmann::json("all") : nlohmann::json(k)}};
    }

    void add_memory(const RunSize& size, MemoryEstimate& memory) const override {
        const double rows = o_.rows.rows, columns = o_.clustering.columns, vpls = size.vpls;
        // R (3r x n floats); per VPL its norm, cluster and sort entry; each thread's row sums;
        // phase 1's centres (3r x c floats); the row pixels ("all": every pixel once).
        const double row_pixels = o_.rows.estimator == RowEstimator::Point ? rows
                                  : o_.rows.block_samples == 0             ? size.pixels
                                                                           : rows * o_.rows.block_samples;
        memory.add("reduced matrix R", 3.0 * rows * vpls * sizeof(float) + vpls * 32.0 +
                                           size.threads * 2.0 * 3.0 * vpls * sizeof(float) +
                                           3.0 * rows * columns * sizeof(float) + std::min(row_pixels, size.pixels) * 4.0,
                   "--rows, " + std::string(kVplFlags));
        memory.add("representatives", columns * sizeof(Vpl), "--columns");
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs& out) const override {
        MethodResult result;
        MrcsResult m = render_mrcs(*in.scene->tracer, *in.gather, in.vpls->vpls, o_, in.clamp, true, in.ranks);
        result.timings.rows = m.rows_seconds;
        result.timings.clustering = m.clustering_seconds;
        result.timings.columns = m.columns_seconds;
        result.rays.rows = m.matrix.shadow_rays;
        result.rays.columns = m.render.shadow_rays;
        finish_vpl_render(in, m.scaled_vpls, m.render.radiance, result);
        for (const Representative& r : m.representatives) result.marked.push_back(r.column);
        result.report["mrcs"] = {{"rows", m.matrix.pixels.size()},
                                 {"columns", m.representatives.size()},
                                 {"clusters", {{"phase1", m.clustering.phase1_clusters},
                                               {"phase2", m.clustering.phase2_clusters},
                                               {"total", m.clustering.clusters.size()}}},
                                 {"dropped_columns", m.clustering.dropped_columns},
                                 {"row_pixels_per_block", m.matrix.pixels.empty() ? 0 : m.matrix.pixels[0].size()},
                                 {"representatives", representative_summary(in.scene->scene, in.vpls->vpls, m)}};
        if (in.ranks.root()) write_mrcs_data(out, m);
        if (seeds_ > 1) {
            result.report["seeds"] = seed_study(out, in, o_, seeds_, result.image);
            result.measured = true;
        }
        return result;
    }

private:
    MrcsOptions o_;
    int seeds_ = 1;
};

}  // namespace

const MethodEntry& mrcs_method() {
    static const MethodEntry entry{
        "mrcs", "Matrix Row-Column Sampling (point or block rows, clustered columns)", MethodInput::Vpls,
        {kRows, columns_flag(), kPhase1, kPhase1Method, kRowEstimator, kBlockSamples, mrcs_seed_flag(), kSeeds},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<MrcsMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
