// Studies (docs/DESIGN.md section 9): a JSON list of runs, each the render command's flags as keys,
// expanded from sweeps, and the results table they make.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace mrcs {

struct StudyRun {
    std::string id;
    nlohmann::json flags;   // render flags by long name, after the defaults and the sweep, as written
    std::string reference;  // id of an earlier run to measure this one against, or empty
    // The keys of `flags` that came from the study's defaults alone: they apply to the runs whose
    // method reads them, where a key the run sets itself is refused by a method that does not.
    std::vector<std::string> defaulted;
    // What makes a run the same run again: its flags and its reference.
    nlohmann::json identity() const { return {{"flags", flags}, {"reference", reference}}; }
};

struct Study {
    std::string file;    // the study file
    std::string folder;  // the folder of the study file, which relative paths start from
    std::string output;  // resolved output folder
    std::vector<StudyRun> runs;
};

// Reads and expands a study: defaults merged under each run, `sweep` expanded into the
// cartesian product of its lists (a list, or {"from": a, "to": b} for the integers a..b), `{key}`
// in ids replaced by the run's value. Refuses, naming the run and the key: a missing or non-string
// id, an id naming a key the run lacks, duplicate ids after expansion, a sweep that expands to
// nothing, a key both set and swept, a reference to a missing or later id.
Study read_study(const std::string& path);
Study expand_study(const nlohmann::json& doc, const std::string& file);

// A value as a command-line token: strings as they are, numbers as JSON writes them, lists
// joined by commas.
std::string flag_text(const nlohmann::json& value);

// One line of results.csv / results.json: `id`, `reference`, the scene and every parameter under
// its flag name, `vpls`, `shadow_rays`, the timings (`time_load` ... `time_render`) and, for a run
// with a reference, the error keys of `compare --json` (with a sparse reference's, section 15).
nlohmann::json result_row(const StudyRun& run, const nlohmann::json& report);
// Writes <output>/results.csv and results.json atomically; rows may be null (not yet run).
void write_results(const std::string& output, const std::vector<nlohmann::json>& rows);

}  // namespace mrcs
