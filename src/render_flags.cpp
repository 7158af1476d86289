#include "mrcs/render_flags.h"

#include "mrcs/camera.h"
#include "mrcs/method.h"

#include <algorithm>

namespace mrcs {

CLI::Option* with_check(CLI::Option* option, const FlagCheck& check) {
    // The validator without a description of its own: the type name says what is allowed, once.
    return option->check(CLI::Validator(check.check, ""))->type_name(check.description);
}

CLI::Option* bind_flag(CLI::App& app, const std::string& names, const std::string& help, const FlagCheck& check,
                       const std::string& default_words, std::function<void(const std::string&)> store) {
    if (check.kind == FlagKind::Bool)
        return app.add_flag_function(names, [store](int64_t) { store("true"); }, help);
    const std::string text = default_words.empty() ? help : help + " (default: " + default_words + ")";
    return with_check(app.add_option_function<std::string>(names, store, text), check);
}

void add_settings(CLI::App& app, RenderArgs& args, std::initializer_list<SettingGroup> groups) {
    for (const Setting& s : settings()) {
        if (std::find(groups.begin(), groups.end(), s.group) == groups.end()) continue;
        const std::string names = s.name == "scene" ? "scene" : s.name == "output" ? "-o,--output" : "--" + s.name;
        CLI::Option* option = bind_flag(app, names, s.help, s.check, s.default_help.empty() ? s.default_text() : s.default_help,
                                        [&args, &s](const std::string& text) { set_setting(args, s, text); });
        if (s.name == "scene") option->required();
    }
}

void add_method_flags(CLI::App& app, RenderSettings& s, const std::vector<std::string>& names,
                      const std::string& group_prefix) {
    std::vector<std::string> added;
    for (const std::string& name : names)
        for (const MethodFlag& flag : find_method(name).flags) {
            if (std::find(added.begin(), added.end(), flag.name) != added.end()) continue;
            added.push_back(flag.name);
            std::string group;
            for (const std::string& taker : names)
                for (const MethodFlag& f : find_method(taker).flags)
                    if (f.name == flag.name) group += (group.empty() ? group_prefix : ", ") + taker;
            bind_flag(app, "--" + flag.name, flag.help, flag.check, flag.default_text,
                      [&s, name = flag.name](const std::string& value) { s.method_flags.set(name, value); })
                ->group(group);
        }
}

void add_render_flags(CLI::App& app, RenderArgs& args) {
    std::vector<std::string> every_method;
    std::string summaries;
    for (const MethodEntry* m : methods()) {
        every_method.push_back(m->name);
        summaries += (summaries.empty() ? "" : "; ") + m->name + " = " + m->summary;
    }
    add_settings(app, args, {SettingGroup::Scene, SettingGroup::Run, SettingGroup::Outputs});
    bind_flag(app, "--method", summaries + " (`mrcs methods` lists them with their flags)", one_of(every_method),
              args.settings.method, [&args](const std::string& name) { args.settings.method = name; });
    add_settings(app, args, {SettingGroup::Vpls, SettingGroup::Sky, SettingGroup::Shading});
    add_method_flags(app, args.settings, every_method);
}

}  // namespace mrcs
