// mrcs: a CPU reference renderer for the many-light problem.
#include "commands.h"

#include "mrcs/common.h"
#include "mrcs/error_text.h"
#include "mrcs/interrupt.h"
#include "mrcs/threading.h"

#include <iostream>

namespace {
// Above the library's own bound (kMessageLimit): messages that name long paths twice stay whole.
constexpr size_t kLastResortLimit = 500;
}  // namespace

int main(int argc, char** argv) {
    mrcs::set_flush_denormals();  // before TBB's arena starts and captures the FP mode
    mrcs::install_interrupt_handlers();
    CLI::App app{"mrcs: ground-truth many-light rendering (every VPL, exactly) and Matrix Row-Column Sampling"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every command");
    std::vector<std::pair<CLI::App*, mrcs::cli::Action>> commands;
    auto add = [&](const char* name, const char* about, mrcs::cli::Action (*make)(CLI::App&)) {
        CLI::App* sub = app.add_subcommand(name, about);
        commands.emplace_back(sub, make(*sub));
    };
    add("render", "render a glTF scene: the full VPL sum (ground truth), MRCS, or a path-traced reference",
        mrcs::cli::add_render_command);
    add("compare", "error of TEST.exr against REF.exr on the light VPLs carry (relative RMSE and more)", mrcs::cli::add_compare_command);
    add("batch", "run a study: many renders from one JSON file, with their errors in results.csv (resumable)",
        mrcs::cli::add_batch_command);
    add("matrix", "write the full matrix A (pixels x VPLs x RGB) as .npy, for analysis", mrcs::cli::add_matrix_command);
    add("bench", "shadow-ray throughput of the full render against a raw Embree loop over the same rays",
        mrcs::cli::add_bench_command);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help
        // The last bound on a message: a flag's value can be any length.
        std::cerr << mrcs::bounded_message(e.what(), kLastResortLimit) << "\nRun with --help or --help-all for more information.\n";
        return e.get_exit_code();
    }
    try {
        for (auto& [sub, action] : commands)
            if (sub->parsed()) return action();
    } catch (const std::exception& e) {
        std::cerr << "mrcs: error: " << mrcs::bounded_message(e.what(), kLastResortLimit) << "\n";
        return 1;
    }
    return 0;
}
