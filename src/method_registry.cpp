// The registry: one line per method. A new method is its header/source pair under methods/ and
// its line here.
#include "mrcs/method.h"

#include "mrcs/common.h"
#include "mrcs/settings.h"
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

std::string either(const std::vector<std::string>& names) {
    std::string text;
    for (size_t i = 0; i < names.size(); ++i)
        text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return text;
}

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
    for (const std::string& name : settings.given)
        if (!method_reads(method, name)) throw Error(not_read_message(method, name));
    for (const auto& [name, text] : settings.method_flags.given())
        if (!method_reads(method, name)) throw Error(not_read_message(method, name));
    return method.create(settings, outputs);
}

}  // namespace mrcs
