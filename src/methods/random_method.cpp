#include "mrcs/methods/random_method.h"

#include "mrcs/full_renderer.h"
#include "mrcs/methods/mrcs_method.h"
#include "mrcs/random_lights.h"

namespace mrcs {

namespace {

class RandomMethod final : public Method {
public:
    explicit RandomMethod(const RenderSettings& s)
        : Method(random_method()),
          columns_(static_cast<int>(s.method_flags.whole(columns_flag()))),
          seed_(mrcs_seed(s)) {}

    nlohmann::json parameters() const override { return {{"columns", columns_}, {"mrcs-seed", seed_}}; }

    void add_memory(const RunSize&, MemoryEstimate& memory) const override {
        memory.add("representatives", static_cast<double>(columns_) * sizeof(Vpl), "--columns");
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs&) const override {
        MethodResult result;
        Stopwatch sampling;  // timed as its clustering
        const std::vector<Vpl> drawn = sample_random_vpls(in.vpls->vpls, columns_, seed_, scene_radius(in.scene->scene));
        result.timings.clustering = sampling.seconds();
        result.report["random"] = {{"distinct_vpls", drawn.size()}};
        Stopwatch render;
        FullRenderResult r = render_full(*in.scene->tracer, *in.gather, drawn, ShadingOptions{in.clamp}, true, in.ranks);
        result.timings.columns = render.seconds();
        result.rays.columns = r.shadow_rays;
        finish_vpl_render(in, drawn, r.radiance, result);
        return result;
    }

private:
    int columns_;
    uint64_t seed_;
};

}  // namespace

const MethodEntry& random_method() {
    static const MethodEntry entry{
        "random",
        "--columns VPLs drawn in proportion to their flux, scaled to stay unbiased (the baseline MRCS's clustering "
        "is measured against), keyed by --mrcs-seed",
        MethodInput::Vpls,
        {columns_flag(), mrcs_seed_flag()},
        [](const RenderSettings& s, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<RandomMethod>(s);
        }};
    return entry;
}

}  // namespace mrcs
