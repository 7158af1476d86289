#include "mrcs/methods/full_method.h"

#include "mrcs/full_renderer.h"

namespace mrcs {

namespace {

class FullMethod final : public Method {
public:
    using Method::Method;

    nlohmann::json parameters() const override { return nlohmann::json::object(); }

    MethodResult render(const PreparedInput& in, const RenderOutputs&) const override {
        MethodResult result;
        Stopwatch render;
        FullRenderResult r = render_full(*in.scene->tracer, *in.gather, in.vpls->vpls, ShadingOptions{in.clamp}, true,
                                         in.ranks);
        result.timings.columns = render.seconds();
        result.rays.columns = r.shadow_rays;
        finish_vpl_render(in, in.vpls->vpls, r.radiance, result);
        return result;
    }
};

}  // namespace

const MethodEntry& full_method() {
    static const MethodEntry entry{
        "full", "every pixel against every VPL (the ground truth)", MethodInput::Vpls, {},
        [](const RenderSettings&, const RenderOutputs&) -> std::unique_ptr<Method> {
            return std::make_unique<FullMethod>(full_method());
        }};
    return entry;
}

}  // namespace mrcs
