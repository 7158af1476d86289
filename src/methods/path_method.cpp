#include "mrcs/methods/path_method.h"

#include "mrcs/common.h"
#include "mrcs/path_tracer.h"

namespace mrcs {

namespace {

const MethodFlag& max_bounces_flag() {
    static const MethodFlag flag{"max-bounces", "diffuse bounces after the first hit (1 = the transport of --levels 1)",
                                 "1", whole_range(0, 64)};
    return flag;
}

class PathMethod final : public Method {
public:
    PathMethod(const RenderSettings& s, const RenderOutputs& outputs)
        : Method(path_method()), max_bounces_(static_cast<int>(s.method_flags.whole(max_bounces_flag()))) {
        // No gather points to take AOVs from, and no clamp.
        if (outputs.aovs) throw Error("--aovs is not available with --method path");
        if (s.bias_compensation)
            throw Error("--bias-compensation needs --method " + method_names(MethodInput::Vpls) +
                        ": the path tracer does not clamp");
    }

    nlohmann::json parameters() const override { return {{"max-bounces", max_bounces_}}; }

    void add_memory(const RunSize& size, MemoryEstimate& memory) const override {
        memory.add("path tracer", size.pixels * (sizeof(dvec3) + sizeof(Color)), kImageFlags);
    }

    MethodResult render(const PreparedInput& in, const RenderOutputs&) const override {
        MethodResult result;
        const PathTracerOptions options{in.settings.spp, max_bounces_, in.settings.seed, in.sky.get(),
                                        in.settings.edge_spp};
        Stopwatch render;
        PathTracerResult r = render_path_traced(*in.scene->tracer, in.camera, options, true, in.ranks);
        result.timings.columns = render.seconds();
        result.rays.columns = r.rays;
        if (in.ranks.root()) result.image = to_image(in.width(), in.height(), r.radiance);
        result.emission = std::move(r.emission);
        result.report = to_json(r.sampling, r.radiance.size());
        return result;
    }

private:
    int max_bounces_;
};

}  // namespace

const MethodEntry& path_method() {
    static const MethodEntry entry{
        "path", "unbiased diffuse path tracer (--spp paths per pixel, --edge-spp at edges)", MethodInput::Camera, {max_bounces_flag()},
        [](const RenderSettings& s, const RenderOutputs& outputs) -> std::unique_ptr<Method> {
            return std::make_unique<PathMethod>(s, outputs);
        }};
    return entry;
}

}  // namespace mrcs
