#include "mrcs/study_runner.h"

#include "mrcs/common.h"
#include "mrcs/error_text.h"
#include "mrcs/log.h"
#include "mrcs/output_paths.h"
#include "mrcs/parse_error.h"
#include "mrcs/passes.h"
#include "mrcs/pipeline.h"
#include "mrcs/ranks.h"
#include "mrcs/report.h"
#include "mrcs/threading.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

namespace mrcs {

namespace {

namespace fs = std::filesystem;

// Keys that the study sets itself.
const char* const kStudyOwned[] = {"output", "png", "report", "threads"};
// Output flags that a study turns on with `true`, written as <output>/<id><suffix>.
const std::pair<const char*, const char*> kOptionalOutputs[] = {
    {"overlay", "_overlay.png"}, {"rows-out", "_rows.npy"}, {"clusters-out", "_clusters.json"}};

// The keys a run can set: the render command's flags by long name, and the optional outputs.
std::vector<std::string> study_keys(const CLI::App& app) {
    std::vector<std::string> keys;
    for (const CLI::Option* option : app.get_options())
        for (const std::string& name : option->get_lnames()) keys.push_back(name);
    keys.push_back("scene");
    for (const auto& [name, suffix] : kOptionalOutputs) keys.push_back(name);
    return keys;
}

ParsedRun parse_run(const Study& study, const StudyRun& run) {
    const std::string where = study.file + ": run \"" + run.id + "\"";
    CLI::App app;
    ParsedRun parsed;
    add_render_flags(app, parsed.args);
    std::vector<std::string> tokens;
    const fs::path base = fs::path(study.output) / run.id;
    // The run's method, if it names one of the registry (else parsing the run says what is wrong).
    const MethodEntry* method = nullptr;
    const nlohmann::json name = run.flags.value("method", nlohmann::json(parsed.args.settings.method));
    for (const MethodEntry* m : methods())
        if (name.is_string() && m->name == name.get<std::string>()) method = m;
    for (const auto& [key, value] : run.flags.items()) {
        if (method && std::find(run.defaulted.begin(), run.defaulted.end(), key) != run.defaulted.end() &&
            !method_reads(*method, key))
            continue;  // a default for the runs that read it
        for (const char* owned : kStudyOwned)
            if (key == owned) throw UsageError(where + ": '" + key + "' is set by the study, not by a run");
        const std::string text = value.is_string() ? value.get<std::string>() : std::string();
        bool output_flag = false;
        for (const auto& [name, suffix] : kOptionalOutputs)
            if (key == name) {
                if (!value.is_boolean()) throw UsageError(where + ": '" + key + "' must be true or false");
                if (value.get<bool>()) tokens.insert(tokens.end(), {"--" + key, base.string() + suffix});
                output_flag = true;
            }
        if (output_flag) continue;
        CLI::Option* option = app.get_option_no_throw(key == "scene" ? key : "--" + key);
        if (!option || key == "help") {
            const std::string nearest = nearest_name(key, study_keys(app));
            throw UsageError(where + ": unknown key '" + key + "' (not a flag of mrcs render" +
                             (nearest.empty() ? "" : "; did you mean " + nearest + "?") + ")");
        }
        if (option->get_expected_max() == 0) {  // a flag without a value
            if (!value.is_boolean()) throw UsageError(where + ": '" + key + "' must be true or false");
            if (value.get<bool>()) tokens.push_back("--" + key);
            continue;
        }
        const Setting* setting = find_setting(key);
        const bool takes_list =
            setting && (setting->check.kind == FlagKind::IntList || setting->check.kind == FlagKind::Rgb);
        const bool list = value.is_array() && takes_list;
        if (!(value.is_number() || value.is_string() || list))
            throw UsageError(where + ": '" + key + "' must be " +
                        (takes_list ? "a number, a string or a list" : "a number or a string") + ", not " +
                        value.type_name());
        if (list)
            for (const nlohmann::json& v : value)
                if (!v.is_number() && !v.is_string())
                    throw UsageError(where + ": '" + key + "' must be a list of numbers or strings");
        std::string token = flag_text(value);
        // A file it reads, relative to the study.
        if (setting && setting->check.kind == FlagKind::File && fs::path(text).is_relative())
            token = (fs::path(study.folder) / text).string();
        if (key == "scene") {
            tokens.insert(tokens.begin(), token);
        } else {
            tokens.push_back("--" + key);
            tokens.push_back(token);
        }
    }
    if (!run.flags.contains("scene")) throw Error(where + ": no 'scene' (set it in the run or in defaults)");
    parsed.args.outputs.exr = base.string() + ".exr";
    parsed.report_path = base.string() + ".json";
    if (!run.reference.empty()) parsed.args.outputs.reference = (fs::path(study.output) / run.reference).string() + ".exr";
    std::reverse(tokens.begin(), tokens.end());  // CLI11 takes its arguments last first
    try {
        app.parse(tokens);
    } catch (const CLI::ParseError& e) {
        throw UsageError(where + ": " + parse_error_text(app, "mrcs render", e));
    }
    if (!fs::is_regular_file(parsed.args.settings.scene))
        throw Error(where + ": scene " + parsed.args.settings.scene + " does not exist");
    // Checked as its render would check it at its start, at its size, with its outputs in the study's
    // folder (made when the study starts).
    try {
        validate_render(parsed.args.settings, parsed.args.outputs, study.output);
        check_render_outputs(parsed.args.outputs, study.output);
    } catch (const UsageError& e) {
        throw UsageError(where + ": " + e.what());
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
    return parsed;
}

// The report a finished run left, if it was made by the same run (same flags and reference).
nlohmann::json finished_report(const StudyRun& run, const ParsedRun& parsed) {
    std::ifstream in(parsed.report_path);
    if (!in || !fs::is_regular_file(parsed.args.outputs.exr)) return nullptr;
    try {
        nlohmann::json report = nlohmann::json::parse(in);
        if (report.value("study_run", nlohmann::json()) == run.identity()) return report;
    } catch (const nlohmann::json::exception&) {
    }
    return nullptr;
}

std::string duration(double seconds) {
    char text[32];
    if (seconds < 120) std::snprintf(text, sizeof text, "%.1f s", seconds);
    else if (seconds < 7200) std::snprintf(text, sizeof text, "%.1f min", seconds / 60);
    else std::snprintf(text, sizeof text, "%.1f h", seconds / 3600);
    return text;
}

// One line per finished run, with the study's ETA.
void print_done(size_t i, size_t n, const StudyRun& run, const nlohmann::json& report, const std::string& who,
                double eta) {
    std::string error;
    if (report.contains("error"))
        error = ", relative RMSE " + std::to_string(100.0 * report["error"]["relative_rmse"].get<double>()) + "%";
    log_info(formatted("[%zu/%zu] %s%s: done in %s%s; study ETA %s", i + 1, n, who.c_str(), run.id.c_str(),
                       duration(report["timings"]["total"].get<double>()).c_str(), error.c_str(), duration(eta).c_str()));
}

// How many references lie between a run and the study's first runs: runs of one wave depend only on
// earlier waves, so a wave's runs can go to different ranks at once.
std::vector<int> waves(const Study& study) {
    std::map<std::string, int> wave_of;
    std::vector<int> wave;
    for (const StudyRun& run : study.runs) {
        wave.push_back(run.reference.empty() ? 0 : wave_of.at(run.reference) + 1);
        wave_of[run.id] = wave.back();
    }
    return wave;
}

}  // namespace

ParsedStudy parse_study(const std::string& path) {
    ParsedStudy parsed{read_study(path), {}};
    for (const StudyRun& run : parsed.study.runs) parsed.runs.push_back(parse_run(parsed.study, run));
    return parsed;
}

void run_study(const ParsedStudy& parsed_study, const StudyOptions& options) {
    const Ranks& world = Ranks::world();
    const Study& study = parsed_study.study;
    const std::vector<ParsedRun>& parsed = parsed_study.runs;
    if (world.root()) fs::create_directories(study.output);
    world.agree();  // the folder exists before any rank checks a run's outputs in it

    // A run is redone when forced, when it has no report of the same run, or when its reference is
    // redone. The root decides, from the files it sees, for every rank.
    const size_t n = study.runs.size();
    std::vector<nlohmann::json> reports(n), rows(n);
    std::vector<char> redo(n, 0), extend(n, 0);
    std::map<std::string, bool> redone;
    if (world.root())
        for (size_t i = 0; i < n; ++i) {
            const StudyRun& run = study.runs[i];
            if (!options.force) reports[i] = finished_report(run, parsed[i]);
            redo[i] = reports[i].is_null() || (!run.reference.empty() && redone[run.reference]);
            redone[run.id] = redo[i];
            // A progressive run whose EXR holds fewer passes of the same settings goes on from it.
            const RenderSettings& s = parsed[i].args.settings;
            const int held = redo[i] && !options.force && s.resume.empty() && s.time_budget <= 0.0
                                 ? resumable_passes(s, parsed[i].args.outputs.exr)
                                 : 0;
            extend[i] = held > 0 && held < s.passes;
        }
    world.broadcast(redo);
    world.broadcast(extend);
    const size_t to_run = static_cast<size_t>(std::count(redo.begin(), redo.end(), 1));
    if (world.root())
        log_info(formatted("batch: %s: %zu runs, %zu to render, %zu done before%s", study.file.c_str(), n, to_run,
                           n - to_run,
                           world.size() == 1 ? ""
                           : options.distribute == Distribute::Runs
                               ? (", dealt to " + std::to_string(world.size()) + " ranks").c_str()
                               : (", each on all " + std::to_string(world.size()) + " ranks").c_str()));

    ThreadScope threads(options.threads);
    RenderCache cache;
    Stopwatch elapsed;
    size_t done = 0;
    const auto render = [&](size_t i, const Ranks& ranks) {
        RenderOutputs outputs = parsed[i].args.outputs;
        outputs.extra_report["study_run"] = study.runs[i].identity();
        RenderSettings settings = parsed[i].args.settings;
        if (extend[i]) {
            settings.resume = outputs.exr;
            if (ranks.root()) log_info(formatted("%s: extends the passes of %s", study.runs[i].id.c_str(), outputs.exr.c_str()));
        }
        return run_render(settings, outputs, cache, ranks);
    };
    // Runs this rank renders: all of them, or about its share when they are dealt.
    const bool dealt = world.size() > 1 && options.distribute == Distribute::Runs;
    const size_t share = dealt ? (to_run + world.size() - 1) / world.size() : to_run;
    const auto eta = [&] {
        return elapsed.seconds() / static_cast<double>(std::max<size_t>(1, done)) *
               static_cast<double>(share > done ? share - done : 0);
    };
    if (!dealt) {
        // Every run on every rank, one after the other.
        for (size_t i = 0; i < n; ++i) {
            const StudyRun& run = study.runs[i];
            if (redo[i]) {
                if (world.root()) log_info(formatted("[%zu/%zu] %s: started", i + 1, n, run.id.c_str()));
                reports[i] = render(i, world);
                ++done;
                if (world.root()) print_done(i, n, run, reports[i], "", eta());
            } else if (world.root()) {
                log_info(formatted("[%zu/%zu] %s: done before, skipped", i + 1, n, run.id.c_str()));
            }
            if (!world.root()) continue;
            rows[i] = result_row(run, reports[i]);
            write_results(study.output, rows);
        }
    } else {
        // Whole runs dealt to ranks, wave by wave; each rank writes the files of its own runs (a
        // shared file system), the root the results.
        const std::vector<int> wave = waves(study);
        const std::string who = "rank " + std::to_string(world.rank()) + ": ";
        for (int w = 0; w <= *std::max_element(wave.begin(), wave.end()); ++w) {
            std::vector<size_t> todo;
            for (size_t i = 0; i < n; ++i)
                if (wave[i] == w && redo[i]) todo.push_back(i);
            nlohmann::json mine = nlohmann::json::object();
            for (size_t k = 0; k < todo.size(); ++k) {
                if (!world.owns(k)) continue;
                const size_t i = todo[k];
                log_info(formatted("[%zu/%zu] %s%s: started", i + 1, n, who.c_str(), study.runs[i].id.c_str()));
                mine[std::to_string(i)] = render(i, Ranks::self());
                ++done;
                print_done(i, n, study.runs[i], mine[std::to_string(i)], who, eta());
            }
            for (const std::string& text : world.gather_strings(mine.dump())) {
                const nlohmann::json theirs = nlohmann::json::parse(text);
                for (const auto& [i, report] : theirs.items()) reports[std::stoul(i)] = report;
            }
            if (!world.root()) continue;
            for (size_t i = 0; i < n; ++i)
                if (wave[i] <= w) rows[i] = result_row(study.runs[i], reports[i]);
            write_results(study.output, rows);
        }
    }
    if (world.root())
        log_info(formatted("batch: %zu runs (%zu rendered) in %s; results in %s/results.csv and results.json", n, to_run,
                           duration(elapsed.seconds()).c_str(), study.output.c_str()));
}


}  // namespace mrcs
