#include "commands.h"

#include "mrcs/method.h"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace mrcs::cli {

Action add_methods_command(CLI::App& app) {
    auto json = std::make_shared<bool>(false);
    app.add_flag("--json", *json, "print the registry as JSON: [{name, summary, input (vpls|camera), flags}]");
    return [json] {
        if (*json) {
            std::printf("%s\n", registry_json().dump(1).c_str());
            return 0;
        }
        // Columns: the method's name, then its summary and, below it, its flags with what they take.
        int name_width = 0, flag_width = 0;
        for (const MethodEntry* m : methods()) {
            name_width = std::max(name_width, static_cast<int>(m->name.size()));
            for (const MethodFlag& f : m->flags) flag_width = std::max(flag_width, static_cast<int>(f.name.size()) + 2);
        }
        for (const MethodEntry* m : methods()) {
            std::printf("%-*s  %s\n", name_width, m->name.c_str(), m->summary.c_str());
            for (const MethodFlag& f : m->flags)
                std::printf("%-*s  %-*s  %s%s\n", name_width, "", flag_width, ("--" + f.name).c_str(),
                            f.check.description.c_str(), f.default_text.empty() ? "" : (" = " + f.default_text).c_str());
        }
        return 0;
    };
}

}  // namespace mrcs::cli
