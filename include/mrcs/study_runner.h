// Running a study (docs/DESIGN.md section 9): every run parsed as `mrcs render` takes it and checked
// before anything renders, runs already done skipped (resume), and under MPI each run on all ranks
// or whole runs dealt to ranks, wave by wave of references.
#pragma once

#include "mrcs/render_flags.h"
#include "mrcs/study.h"

#include <string>
#include <vector>

namespace mrcs {

// Under MPI: every run on all ranks, or whole runs dealt to ranks.
enum class Distribute { Render, Runs };

struct StudyOptions {
    bool force = false;  // render every run again
    int threads = 0;     // 0: all cores (under MPI, per rank)
    Distribute distribute = Distribute::Render;
};

// A study run as `mrcs render` would take it.
struct ParsedRun {
    RenderArgs args;
    std::string report_path;
};

// A study read, expanded and every run parsed: an Error naming the run and the key otherwise.
struct ParsedStudy {
    Study study;
    std::vector<ParsedRun> runs;
};
ParsedStudy parse_study(const std::string& path);

// Renders the runs not done before, writing each run's files and the study's results.csv and
// results.json as it goes; progress, the ETA and a last line to the log (log.h).
void run_study(const ParsedStudy& study, const StudyOptions& options);

}  // namespace mrcs
