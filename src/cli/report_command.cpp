// mrcs report: the study's web page (docs/DESIGN.md section 19). The page is written by the Python
// analysis (mrcs.analysis.report: it reads the results with mrcs.analysis, maps the errors with the
// module's compare and HDR-FLIP with flip-evaluator, plots with matplotlib), so this command checks
// its flags and runs that in the project's venv.
#include "commands.h"

#include "mrcs/common.h"
#include "mrcs/flag_checks.h"
#include "mrcs/render_flags.h"

#include <nlohmann/json.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

extern char** environ;

namespace mrcs::cli {

namespace {

struct ReportArgs {
    std::vector<std::string> inputs, plots;
    std::string output;
    int max_runs = 12;
    std::string precision = "half";
    bool no_hdr_flip = false;
};

bool executable(const std::string& path) { return ::access(path.c_str(), X_OK) == 0; }

// The Python that writes the page: MRCS_PYTHON, else the venv of scripts/setup.sh beside the build
// this binary is in (build/mrcs -> .venv), else the one in the source tree it was built from.
std::string report_python() {
    if (const char* chosen = std::getenv("MRCS_PYTHON"); chosen && *chosen) {
        if (!executable(chosen)) throw UsageError(std::string("MRCS_PYTHON=") + chosen + " is not an executable");
        return chosen;
    }
    std::vector<std::string> tried;
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) tried.push_back((self.parent_path().parent_path() / ".venv" / "bin" / "python").string());
    tried.push_back(MRCS_SOURCE_DIR "/.venv/bin/python");
    for (const std::string& path : tried)
        if (executable(path)) return path;
    throw Error("mrcs report writes its page with the Python module (mrcs.analysis), and there is no venv at " +
                tried.front() + (tried.size() > 1 ? " or " + tried.back() : std::string()) +
                ": run scripts/setup.sh, or set MRCS_PYTHON to a Python where this project is pip-installed");
}

// Runs mrcs.analysis.report's command line in `python` with the arguments as JSON; its exit status.
int run_report(const ReportArgs& args) {
    const std::string python = report_python();
    const nlohmann::json kwargs = {{"inputs", args.inputs},     {"output", args.output},
                                   {"max_runs", args.max_runs}, {"precision", args.precision},
                                   {"hdr_flip", !args.no_hdr_flip}, {"plots", args.plots}};
    // An import error is the venv's, not the report's: say so in one line.
    const std::string program =
        "import sys\n"
        "try:\n"
        "    from mrcs.analysis.study_report import command_line\n"
        "except ImportError as e:\n"
        "    sys.exit('mrcs: error: ' + sys.executable + ' cannot import mrcs.analysis.study_report (' + str(e) + '): '\n"
        "             'pip install . into it (scripts/setup.sh)')\n"
        "sys.exit(command_line(sys.argv[1]))\n";
    const std::string payload = kwargs.dump();
    std::vector<char*> argv = {const_cast<char*>(python.c_str()), const_cast<char*>("-c"),
                               const_cast<char*>(program.c_str()), const_cast<char*>(payload.c_str()), nullptr};
    pid_t child = 0;
    if (const int err = posix_spawn(&child, python.c_str(), nullptr, nullptr, argv.data(), environ))
        throw Error("cannot run " + python + ": " + std::strerror(err));
    int status = 0;
    while (waitpid(child, &status, 0) < 0)
        if (errno != EINTR) throw Error(std::string("waiting for the report's Python: ") + std::strerror(errno));
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

Action add_report_command(CLI::App& app) {
    auto args = std::make_shared<ReportArgs>();
    app.add_option("input", args->inputs,
                   "a study file (its output folder's results), a study's output folder (results.json), or the "
                   "JSON reports of renders (mrcs render --report; a render with --reference is compared to it)")
        ->type_name("STUDY.json|RESULTS_DIR|REPORT.json")->required();
    app.add_option("-o,--output", args->output,
                   "folder of the page: index.html (open it from the file system: it needs no network), data/ "
                   "(the images, as deflated half or float pixels), reports/ (each run's JSON report), plots/")
        ->type_name("DIR")->required();
    with_check(app.add_option("--max-runs", args->max_runs,
                              "images of at most N runs per scene, beside its reference: each method's run of "
                              "the lowest error first, then the next lowest of each in turn; every run is in the "
                              "table (default: 12)"),
               whole_range(1, 1000));
    app.add_option("--precision", args->precision,
                   "pixels as 16-bit (half) or 32-bit (float) floats; half keeps a report small enough to "
                   "commit (default: half)")
        ->check(CLI::IsMember({"half", "float"}).description(""))->type_name("half|float");
    app.add_flag("--no-hdr-flip", args->no_hdr_flip,
                 "no HDR-FLIP maps (by default each run against a whole-image reference has one; a sparse "
                 "reference has none)");
    app.add_option("--plots", args->plots, "figures (PNG, SVG) to show with the study's own plot, copied into DIR")
        ->type_name("FILE")->check(CLI::ExistingFile.description(""));
    return [args] { return run_report(*args); };
}

}  // namespace mrcs::cli
