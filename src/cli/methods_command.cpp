#include "commands.h"

#include "mrcs/method.h"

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
        for (const MethodEntry* m : methods()) {
            std::printf("%-8s %s\n", m->name.c_str(), m->summary.c_str());
            for (const MethodFlag& f : m->flags)
                std::printf("         --%s %s%s\n", f.name.c_str(), f.check.description.c_str(),
                            f.default_text.empty() ? "" : (" = " + f.default_text).c_str());
        }
        return 0;
    };
}

}  // namespace mrcs::cli
