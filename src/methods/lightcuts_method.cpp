#include "mrcs/methods/lightcuts_method.h"

#include "mrcs/lightcuts.h"
#include "mrcs/output_paths.h"

#include <limits>

namespace mrcs {

namespace {

const MethodFlag kError{"lightcuts-error",
                        "epsilon: a cut is refined while its largest node bound exceeds epsilon x its estimate "
                        "(luminance); 0 with --max-cut >= the VPLs is the full render",
                        "0.02", finite_range(0.0, 1.0)};
const MethodFlag kMaxCut{"max-cut", "nodes in one gather point's cut at most", "1000", whole_range(1, 1 << 26)};
const MethodFlag kSeed{"lightcuts-seed", "seed of the light trees' representatives; default --seed", "",
                       whole_range(0, std::numeric_limits<int64_t>::max()), true};
const MethodFlag kCutMap{"cut-map", "also write a PNG of the cut size per pixel in false colour, with its scale", "",
                         any_text("FILE.png")};

class LightcutsMethod final : public Method {
public:
    explicit LightcutsMethod(const RenderSettings& s) : Method(lightcuts_method()) {
        const MethodFlagValues& f = s.method_flags;
        error_ = f.number(kError);
        options_.error = static_cast<float>(error_);
        options_.max_cut = static_cast<int>(f.whole(kMaxCut));
        options_.seed = f.given(kSeed) ? static_cast<uint64_t>(f.whole(kSeed)) : s.seed;
        if (f.given(kCutMap)) cut_map_ = f.text(kCutMap);
    }

    nlohmann::json parameters() const override {
        return {{"lightcuts-error", error_}, {"max-cut", options_.max_cut}, {"lightcuts-seed", options_.seed}};
    }

    void add_memory(const RunSize& size, MemoryEstimate& memory) const override {
        // Two trees' worth of nodes at most (2n - 1 each kind), and each thread's cut heap.
        memory.add("light trees", 2.0 * size.vpls * sizeof(LightTree::Node), "--max-vpls");
        memory.add("cut sizes", size.pixels * sizeof(uint32_t), "--width");
    }

    void check_run(int, int, const RenderOutputs&, const std::string& made_folder) const override {
        if (!cut_map_.empty()) check_output_path("--cut-map", cut_map_, OutputKind::Png, made_folder);
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs&) const override {
        MethodResult result;
        LightcutsOptions o = options_;
        o.clamp_distance = in.clamp;
        Stopwatch render;
        LightcutsResult r = render_lightcuts(*in.scene->tracer, *in.gather, in.vpls->vpls, o, in.scene->diagonal, true,
                                             in.ranks);
        result.timings.clustering = r.build_seconds;  // the trees, as MRCS's clustering
        result.timings.columns = render.seconds() - r.build_seconds;
        result.rays.columns = r.shadow_rays;
        if (in.ranks.root()) {
            result.report["lightcuts"] = lightcuts_report(r);
            if (!cut_map_.empty()) write_cut_map(cut_map_, *in.gather, r);
        }
        finish_vpl_render(in, in.vpls->vpls, r.radiance, result);
        return result;
    }

private:
    double error_;  // as given: the report's parameter, options_.error its float
    LightcutsOptions options_;
    std::string cut_map_;
};

}  // namespace

const MethodEntry& lightcuts_method() {
    static const MethodEntry entry{
        "lightcuts",
        "Lightcuts (Walter et al. 2005): per gather point, a cut through light trees over the VPLs, each node "
        "shaded by one representative, refined until every node's bound is under --lightcuts-error of the estimate",
        MethodInput::Vpls,
        {kError, kMaxCut, kSeed, kCutMap},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<LightcutsMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
