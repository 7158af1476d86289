#include "commands.h"
#include "render_flags.h"

#include "mrcs/threading.h"

#include <memory>

namespace mrcs::cli {

Action add_render_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    add_render_flags(app, *args);
    return [args] {
        ThreadScope threads(args->threads);
        RenderCache cache;
        const nlohmann::json report = run_render(args->settings, args->outputs, cache);
        if (Ranks::world().root()) print_render_summary(report);
        return 0;
    };
}

}  // namespace mrcs::cli
