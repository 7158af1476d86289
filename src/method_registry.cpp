// The registry: one line per method. A new method is its header/source pair under methods/ and
// its line here.
#include "mrcs/method.h"

#include "mrcs/common.h"
#include "mrcs/methods/full_method.h"
#include "mrcs/methods/lightcuts_method.h"
#include "mrcs/methods/lightslice_method.h"
#include "mrcs/methods/mrcs_method.h"
#include "mrcs/methods/path_method.h"
#include "mrcs/methods/random_method.h"

#include <algorithm>

namespace mrcs {

const std::vector<const MethodEntry*>& methods() {
    static const std::vector<const MethodEntry*> registry = {
        &full_method(),
        &mrcs_method(),
        &random_method(),
        &path_method(),
        &lightcuts_method(),
        &lightslice_method(),
    };
    return registry;
}

nlohmann::json registry_json() {
    nlohmann::json list = nlohmann::json::array();
    for (const MethodEntry* m : methods()) {
        nlohmann::json flags = nlohmann::json::array();
        for (const MethodFlag& f : m->flags)
            flags.push_back({{"name", f.name}, {"default", f.default_text}, {"allowed", f.check.description},
                             {"help", f.help}});
        list.push_back({{"name", m->name},
                        {"summary", m->summary},
                        {"input", m->input == MethodInput::Vpls ? "vpls" : "camera"},
                        {"flags", flags}});
    }
    return list;
}

namespace {

// "a", "a or b", "a, b or c".
std::string either(const std::vector<std::string>& names) {
    std::string text;
    for (size_t i = 0; i < names.size(); ++i)
        text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return text;
}

bool takes(const MethodEntry& method, const std::string& flag) {
    return std::any_of(method.flags.begin(), method.flags.end(), [&](const MethodFlag& f) { return f.name == flag; });
}

}  // namespace

const MethodEntry& find_method(const std::string& name) {
    std::vector<std::string> names;
    for (const MethodEntry* m : methods()) {
        if (m->name == name) return *m;
        names.push_back(m->name);
    }
    throw Error("--method: '" + name + "' is not " + either(names));
}

std::string method_names(MethodInput input) {
    std::vector<std::string> names;
    for (const MethodEntry* m : methods())
        if (m->input == input) names.push_back(m->name);
    return either(names);
}

std::unique_ptr<Method> make_method(const RenderSettings& settings, const RenderOutputs& outputs) {
    const MethodEntry& method = find_method(settings.method);
    for (const MethodEntry* other : methods())
        for (const MethodFlag& flag : other->flags)
            if (flag.refused_by_other_methods && !takes(method, flag.name) &&
                settings.method_flags.differs_from_default(flag)) {
                std::vector<std::string> takers;
                for (const MethodEntry* m : methods())
                    if (takes(*m, flag.name)) takers.push_back(m->name);
                throw Error("--" + flag.name + " needs --method " + either(takers));
            }
    return method.create(settings, outputs);
}

}  // namespace mrcs
