#include "mrcs/methods/mrcs_method.h"

#include "mrcs/common.h"
#include "mrcs/image_io.h"
#include "mrcs/mrcs.h"
#include "mrcs/npy.h"
#include "mrcs/output_paths.h"
#include "mrcs/overlay.h"
#include "mrcs/pixel_blocks.h"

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
                                 "", whole_range(0, std::numeric_limits<int64_t>::max()), true};
    return flag;
}

uint64_t mrcs_seed(const RenderSettings& s) {
    return s.method_flags.given(mrcs_seed_flag()) ? static_cast<uint64_t>(s.method_flags.whole(mrcs_seed_flag()))
                                                  : s.seed;
}

const MethodFlag& phase1_flag() {
    static const MethodFlag flag{"phase1", "clusters made by phase 1 (default round(2c/3)); phase 2 splits up to c", "",
                                 whole_range(0, 1 << 26)};
    return flag;
}

const MethodFlag& phase1_method_flag() {
    static const MethodFlag flag{"phase1-method",
                                 "phase 1: sampling (the paper), farthest (the report) or uniform (the report's "
                                 "simplified one)",
                                 "sampling", one_of({"sampling", "farthest", "uniform"})};  // Phase1Method's order
    return flag;
}

const MethodFlag& row_estimator_flag() {
    static const MethodFlag flag{"row-estimator",
                                 "rows: point (one random pixel per block or gather point per slice, the paper) or "
                                 "block (mean of --block-samples of them)",
                                 "point", one_of({"point", "block"})};  // RowEstimator's order
    return flag;
}

// "all" (every pixel of the block, every gather point of the slice) or a count.
const MethodFlag& block_samples_flag() {
    static const MethodFlag flag{
        "block-samples", "block estimator: stratified pixels (gather points) averaged per block (slice), or 'all'", "4",
        FlagCheck{[](std::string& value) -> std::string {
                      if (value == "all") return {};
                      if (!whole_range(1, 1 << 20).check(value).empty())
                          return "'" + value + "' is neither a whole number in [1, 1048576] nor 'all'";
                      return {};
                  },
                  "K|all", FlagKind::Text, {}}};
    return flag;
}

const MethodFlag& seeds_flag() {
    static const MethodFlag flag{"seeds",
                                 "render K estimates (mrcs seeds S..S+K-1) on the same VPLs and report the relative "
                                 "RMSE of each against the full render (or --reference), with mean and std",
                                 "1", whole_range(1, 100000)};
    return flag;
}

ClusteringOptions clustering_options(const RenderSettings& s) {
    const MethodFlagValues& f = s.method_flags;
    ClusteringOptions o;
    o.columns = static_cast<int>(f.whole(columns_flag()));
    o.phase1 = f.given(phase1_flag()) ? static_cast<int>(f.whole(phase1_flag())) : -1;
    o.phase1_method = f.choice<Phase1Method>(phase1_method_flag());
    return o;
}

RowChoice row_choice(const RenderSettings& s) {
    const MethodFlagValues& f = s.method_flags;
    return {f.choice<RowEstimator>(row_estimator_flag()),
            f.text(block_samples_flag()) == "all" ? 0 : static_cast<int>(f.whole(block_samples_flag()))};
}

int seed_count(const RenderSettings& s) {
    const int seeds = static_cast<int>(s.method_flags.whole(seeds_flag()));
    if (s.bias_compensation && seeds > 1)
        throw Error("--seeds does not take --bias-compensation: the seeds' estimates are measured without it");
    if (s.progressive() && seeds > 1)
        throw Error("--seeds does not take --passes, --time-budget or --resume: passes are independent estimates "
                    "already, and their spread is the report's passes.relative_standard_error");
    return seeds;
}

nlohmann::json shared_parameters(const ClusteringOptions& c, const RowChoice& rows, uint64_t seed) {
    return {{"columns", c.columns},
            {"mrcs-seed", seed},
            {"phase1", c.phase1_clusters()},
            {"phase1-method", phase1_method_flag().check.choices.at(static_cast<size_t>(c.phase1_method))},
            {"row-estimator", row_estimator_flag().check.choices.at(static_cast<size_t>(rows.estimator))},
            {"block-samples", rows.block_samples == 0 ? nlohmann::json("all") : nlohmann::json(rows.block_samples)}};
}

namespace {

const MethodFlag kRows{"rows", "rows r, one per near-square pixel block", "300", whole_range(1, 1 << 20)};
const MethodFlag kRowsOut{"rows-out", "write the reduced matrix R as .npy (blocks x VPLs x RGB, float32)", "",
                          any_text("FILE.npy")};
const MethodFlag kClustersOut{"clusters-out", "write the cluster of every VPL, the representatives and the row pixels as JSON",
                              "", any_text("FILE.json")};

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

// R's rows as (blocks x VPLs x RGB), the layout of A, one block at a time.
template <class Sink>
void for_each_block(const Eigen::MatrixXf& R, const Sink& sink) {
    const size_t blocks = static_cast<size_t>(R.rows() / 3), n = static_cast<size_t>(R.cols());
    std::vector<float> row(3 * n);
    for (size_t b = 0; b < blocks; ++b) {
        for (size_t j = 0; j < n; ++j)
            for (int c = 0; c < 3; ++c) row[3 * j + c] = R(3 * b + c, j);
        sink(row.data(), row.size());
    }
}

nlohmann::json clusters_json(const MrcsResult& m) {
    std::vector<int64_t> cluster_of(m.norms.size(), -1);
    for (size_t k = 0; k < m.clustering.clusters.size(); ++k)
        for (uint32_t j : m.clustering.clusters[k]) cluster_of[j] = static_cast<int64_t>(k);
    nlohmann::json reps = nlohmann::json::array();
    for (const Representative& r : m.representatives)
        reps.push_back({{"vpl", r.column}, {"cluster", cluster_of[r.column]}, {"scale", r.scale}});
    return {{"cluster_of_vpl", cluster_of},
            {"representatives", reps},
            {"row_pixels", m.matrix.pixels},
            {"column_norms", m.norms}};
}

// --rows-out and --clusters-out, and the same in memory where outputs asks.
void write_mrcs_data(const std::string& rows_out, const std::string& clusters_out, const RenderOutputs& out,
                     const MrcsResult& m, MethodResult& result) {
    const Eigen::MatrixXf& R = m.matrix.R;
    const size_t blocks = static_cast<size_t>(R.rows() / 3), n = static_cast<size_t>(R.cols());
    if (!rows_out.empty()) write_npy(rows_out, {blocks, n, 3}, [&](const auto& sink) { for_each_block(R, sink); });
    if (!clusters_out.empty()) write_json(clusters_out, clusters_json(m));
    if (out.keep.count(kReducedMatrixExtra)) {
        ReducedMatrixData kept;
        kept.blocks = blocks;
        kept.vpls = n;
        kept.rows.clear();
        kept.rows.reserve(blocks * n * 3);
        for_each_block(R, [&](const float* v, size_t count) { kept.rows.insert(kept.rows.end(), v, v + count); });
        kept.clusters = clusters_json(m);
        result.extras[kReducedMatrixExtra] = std::move(kept);
    }
}

class MrcsMethod final : public Method {
public:
    explicit MrcsMethod(const RenderSettings& s) : Method(mrcs_method()) {
        o_.rows.rows = static_cast<int>(s.method_flags.whole(kRows));
        const RowChoice rows = row_choice(s);
        o_.rows.estimator = rows.estimator;
        o_.rows.block_samples = rows.block_samples;
        o_.clustering = clustering_options(s);
        o_.seed = mrcs_seed(s);
        seeds_ = seed_count(s);
        if (s.method_flags.given(kRowsOut)) rows_out_ = s.method_flags.text(kRowsOut);
        if (s.method_flags.given(kClustersOut)) clusters_out_ = s.method_flags.text(kClustersOut);
    }

    nlohmann::json parameters() const override {
        nlohmann::json p = shared_parameters(o_.clustering, {o_.rows.estimator, o_.rows.block_samples}, o_.seed);
        p["rows"] = o_.rows.rows;
        return p;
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

    void check_run(int width, int height, const RenderOutputs&, const std::string& made_folder) const override {
        check_block_count(width, height, o_.rows.rows, "--rows");
        if (!rows_out_.empty()) check_output_path("--rows-out", rows_out_, OutputKind::Npy, made_folder);
        if (!clusters_out_.empty()) check_output_path("--clusters-out", clusters_out_, OutputKind::Json, made_folder);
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
        std::vector<uint32_t> marked;
        for (const Representative& r : m.representatives) marked.push_back(r.column);
        result.extras[kMarkedExtra] = std::move(marked);
        result.report["mrcs"] = {{"rows", m.matrix.pixels.size()},
                                 {"columns", m.representatives.size()},
                                 {"clusters", {{"phase1", m.clustering.phase1_clusters},
                                               {"phase2", m.clustering.phase2_clusters},
                                               {"total", m.clustering.clusters.size()}}},
                                 {"dropped_columns", m.clustering.dropped_columns},
                                 {"row_pixels_per_block", m.matrix.pixels.empty() ? 0 : m.matrix.pixels[0].size()},
                                 {"representatives", representative_summary(in.scene->scene, in.vpls->vpls, m)}};
        if (in.ranks.root()) write_mrcs_data(rows_out_, clusters_out_, out, m, result);
        if (seeds_ > 1) {
            result.report["seeds"] = seed_study(in, out, o_.seed, seeds_, result.image, [&](uint64_t seed) {
                MrcsOptions o = o_;
                o.seed = seed;
                return render_mrcs(*in.scene->tracer, *in.gather, in.vpls->vpls, o, in.clamp, false, in.ranks)
                    .render.radiance;
            });
            result.measured = true;
        }
        return result;
    }

private:
    MrcsOptions o_;
    int seeds_ = 1;
    std::string rows_out_, clusters_out_;
};

}  // namespace

const MethodEntry& mrcs_method() {
    static const MethodEntry entry{
        "mrcs", "Matrix Row-Column Sampling (point or block rows, clustered columns)", MethodInput::Vpls,
        {kRows, columns_flag(), phase1_flag(), phase1_method_flag(), row_estimator_flag(), block_samples_flag(),
         mrcs_seed_flag(), seeds_flag(), kRowsOut, kClustersOut},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<MrcsMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
