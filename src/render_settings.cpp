#include "mrcs/render_settings.h"

#include "mrcs/common.h"
#include "mrcs/method.h"
#include "mrcs/settings.h"

namespace mrcs {

VplOptions RenderSettings::vpl_options() const {
    VplOptions o = vpl;
    o.seed = seed;
    for (int n : o.hemicube)
        if (n % 2 != 0) throw Error("--hemicube: resolution " + std::to_string(n) + " is odd; it must be even");
    return o;
}

nlohmann::json RenderSettings::to_json(const Method& m) const {
    RenderArgs args;
    args.settings = *this;
    nlohmann::json j = {{"method", m.entry().name}};
    for (const Setting& s : settings()) {
        if (!s.parameter || !s.read_by(m.entry()) || (s.needs_sky && !has_sky())) continue;
        const nlohmann::json v = s.value(args);
        if (!v.is_null()) j[s.name] = v;
    }
    j.update(m.parameters());
    return j;
}

}  // namespace mrcs
