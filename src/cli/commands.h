// The subcommands of the mrcs command line; each registers its flags and returns its action.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace mrcs::cli {

using Action = std::function<int()>;

Action add_render_command(CLI::App& app);
Action add_compare_command(CLI::App& app);
Action add_bench_command(CLI::App& app);
Action add_matrix_command(CLI::App& app);
Action add_batch_command(CLI::App& app);
Action add_methods_command(CLI::App& app);
Action add_report_command(CLI::App& app);

}  // namespace mrcs::cli
