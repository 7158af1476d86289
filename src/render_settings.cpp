#include "mrcs/render_settings.h"

#include "mrcs/common.h"
#include "mrcs/method.h"

namespace mrcs {

VplOptions RenderSettings::vpl_options() const {
    VplOptions o = vpl;
    o.seed = seed;
    for (int n : o.hemicube)
        if (n % 2 != 0) throw Error("--hemicube: resolution " + std::to_string(n) + " is odd; it must be even");
    return o;
}

nlohmann::json RenderSettings::to_json(const Method& m) const {
    const bool index = !camera.empty() && camera.find_first_not_of("0123456789") == std::string::npos;
    nlohmann::json j = {{"method", m.entry().name},
                        {"camera", index ? nlohmann::json(std::stoll(camera)) : nlohmann::json(camera)},
                        {"spp", spp},
                        {"edge-spp", edge_spp},
                        {"seed", seed}};
    if (has_sky()) {
        if (!env.empty()) j["env"] = env;
        else j["env-color"] = env_color;
        j["env-scale"] = env_scale;
    }
    if (m.entry().input == MethodInput::Vpls) {
        j["sun-grid"] = vpl.sun_grid;
        if (has_sky()) j.update({{"env-lights", vpl.env_lights}, {"env-grid", vpl.env_grid}});
        j.update({{"levels", vpl.levels},
                  {"area-samples", vpl.area_samples},
                  {"hemicube", vpl.hemicube},
                  {"jitter", vpl.jitter},
                  {"vpl-weights", vpl.weights == VplWeights::Seed ? "seed" : "formfactor"},
                  {"vpl-sampling", vpl.sampling == VplSampling::Random ? "random" : "hemicube"},
                  {"clamp-distance", clamp_distance},
                  {"bias-compensation", bias_compensation}});
    }
    j.update(m.parameters());
    return j;
}

}  // namespace mrcs
