#include "commands.h"

namespace mrcs::cli {

Action add_bench_command(CLI::App& app) {
    return [] { return 0; };
}

}  // namespace mrcs::cli
