// mrcs: a CPU reference renderer for the many-light problem.
#include "commands.h"

#include "mrcs/common.h"
#include "mrcs/error_text.h"
#include "mrcs/interrupt.h"
#include "mrcs/parse_error.h"
#include "mrcs/ranks.h"
#include "mrcs/ray_tracer.h"
#include "mrcs/report.h"
#include "mrcs/threading.h"

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

namespace {
// Above the library's own bound (kMessageLimit): messages that name long paths twice stay whole.
constexpr size_t kLastResortLimit = 500;
}  // namespace

namespace {

// Exit statuses (docs/DESIGN.md section 6): a usage error (an unknown command or flag, a bad value,
// a missing argument) and any other failure.
constexpr int kUsageStatus = 2;
constexpr int kFailureStatus = 1;

// Every error is one line "mrcs: error: ...". Under MPI every rank runs the command; a failure on
// any of them ends all of them with its message, printed once by the root.
int fail(const std::string& message, int code) {
    const std::string agreed = mrcs::Ranks::world().fail(mrcs::bounded_message(message, kLastResortLimit));
    if (mrcs::Ranks::world().root()) std::cerr << "mrcs: error: " << agreed << "\n";
    return code;
}

std::vector<std::string> command_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
    return names;
}

// "a, b or c".
std::string either(const std::vector<std::string>& names) {
    std::string text;
    for (size_t i = 0; i < names.size(); ++i) text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return text;
}

// What is wrong with a command line that does not name a command, if anything (CLI11 would only
// say "A subcommand is required").
std::string command_error(const CLI::App& app, int argc, char** argv) {
    const std::vector<std::string> names = command_names(app);
    if (argc < 2) return "a command is required: " + either(names) + " (mrcs --help)";
    const std::string first = argv[1];
    if (std::find(names.begin(), names.end(), first) != names.end()) return {};
    if (first.size() > 1 && first[0] == '-') {
        const std::vector<std::string> flags = mrcs::flag_names(app);
        if (std::find(flags.begin(), flags.end(), first) != flags.end()) return {};  // --help, --version
        return "unknown flag " + first + " for mrcs" + mrcs::did_you_mean(first, flags) + "; a command comes first: " +
               either(names);
    }
    return "unknown command '" + first + "'" + mrcs::did_you_mean(first, names);
}

std::string version_text() {
    const nlohmann::json p = mrcs::platform_json(mrcs::probe_embree(mrcs::EmbreeOptions::from_environment()));
    const nlohmann::json& e = p["embree"];
    return "mrcs " MRCS_VERSION "\nembree " + e["version"].get<std::string>() + ", MRCS_EMBREE_CONFIG=\"" +
           e["config"].get<std::string>() + "\", packets " + std::to_string(e["packet_width"].get<int>()) +
           " wide (native " + std::to_string(e["native_width"].get<int>()) + ")\nbuild " +
           p["build"]["compiler"].get<std::string>() + ", " + p["build"]["flags"].get<std::string>() + "\ncpu " +
           p["cpu"].get<std::string>();
}

int run(int argc, char** argv) {
    CLI::App app{"mrcs: ground-truth many-light rendering (every VPL, exactly) and Matrix Row-Column Sampling"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every command");
    app.set_version_flag("--version", version_text,
                         "the version, and which Embree kernels would run here (MRCS_EMBREE_CONFIG, "
                         "MRCS_PACKET_WIDTH) with the build's compiler and flags; fails where the config cannot run");
    app.footer(std::string("Under MPI (mpirun -np P mrcs render|batch|bench ...): ranks share the work, rank 0 writes "
                           "every file; compare, matrix and report run on rank 0 alone. This build ") +
               (mrcs::Ranks::built_with_mpi() ? "has MPI." : "has no MPI: it runs as one process."));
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
    add("methods", "list the rendering methods (--method NAME) and their own flags", mrcs::cli::add_methods_command);
    add("report", "a study's web page: every run beside its reference, error maps, zoom, exposure, numbers "
        "(opens from file://)", mrcs::cli::add_report_command);
    const mrcs::Ranks& world = mrcs::Ranks::world();
    if (const std::string wrong = command_error(app, argc, argv); !wrong.empty()) return fail(wrong, kUsageStatus);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        return fail(mrcs::parse_error_text(app, "mrcs", e), kUsageStatus);
    } catch (const std::exception& e) {  // --version on a config Embree refuses
        return fail(e.what(), kFailureStatus);
    }
    try {
        int code = 0;
        for (auto& [sub, action] : commands)
            if (sub->parsed() && (world.root() || sub->get_name() == "render" || sub->get_name() == "batch" ||
                                  sub->get_name() == "bench"))
                code = action();
        world.agree();  // a rank that failed after the last collective fails the job too
        return code;
    } catch (const mrcs::RankFailure& e) {
        if (world.root()) std::cerr << "mrcs: error: " << mrcs::bounded_message(e.what(), kLastResortLimit) << "\n";
        return kFailureStatus;
    } catch (const mrcs::UsageError& e) {
        return fail(e.what(), kUsageStatus);
    } catch (const std::exception& e) {
        return fail(e.what(), kFailureStatus);
    }
}

}  // namespace

int main(int argc, char** argv) {
    mrcs::set_flush_denormals();  // before TBB's arena starts and captures the FP mode
    mrcs::install_interrupt_handlers();
    try {
        mrcs::Ranks::init(&argc, &argv);
    } catch (const std::exception& e) {
        std::cerr << "mrcs: error: " << e.what() << "\n";
        return 1;
    }
    const int code = run(argc, argv);
    mrcs::Ranks::shutdown();
    return code;
}
