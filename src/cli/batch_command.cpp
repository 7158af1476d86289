#include "commands.h"

#include "mrcs/study_runner.h"

#include <cstdio>
#include <map>
#include <memory>

namespace mrcs::cli {

namespace {

struct BatchArgs {
    std::string study;
    bool list = false;
    StudyOptions options;
};

int run_batch(const BatchArgs& args) {
    const ParsedStudy parsed = parse_study(args.study);  // every run is checked before anything runs
    if (args.list) {
        for (const StudyRun& run : parsed.study.runs)
            std::printf("%s %s\n", run.id.c_str(), run.identity().dump().c_str());
        return 0;
    }
    run_study(parsed, args.options);
    return 0;
}

}  // namespace

Action add_batch_command(CLI::App& app) {
    auto args = std::make_shared<BatchArgs>();
    app.add_option("study", args->study,
                   "study file (JSON): {\"output\": FOLDER, \"defaults\": {FLAGS}, \"runs\": [{\"id\": ..., FLAGS, "
                   "\"sweep\": {FLAG: [VALUES]}, \"reference\": ID}]}; FLAGS are mrcs render's long flag names "
                   "without --; see docs/DESIGN.md section 9")
        ->type_name("STUDY.json")->required();
    app.add_flag("--force", args->options.force,
                 "render every run again, even those whose report exists with the same flags");
    app.add_flag("--list", args->list, "check the study and print its expanded runs, without rendering");
    with_check(app.add_option("--threads", args->options.threads,
                              "worker threads (0 = all cores; under MPI, per rank); the output does not depend on "
                              "it (default: 0)"),
               whole_range(0, 1024));
    app.add_option("--distribute", args->options.distribute,
                   "under MPI: 'render' runs each run on all ranks, one run after another (rank 0 writes every "
                   "file); 'runs' deals whole runs to ranks, wave by wave of references (each rank writes its own "
                   "runs' files: the output folder must be shared); the files are the same either way (default: render)")
        ->transform(CLI::CheckedTransformer(std::map<std::string, Distribute>{{"render", Distribute::Render},
                                                                              {"runs", Distribute::Runs}})
                       .description(""))
        ->type_name("render|runs");
    return [args] { return run_batch(*args); };
}

}  // namespace mrcs::cli
