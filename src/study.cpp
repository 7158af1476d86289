#include "mrcs/study.h"

#include "mrcs/common.h"
#include "mrcs/image_io.h"
#include "mrcs/report.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace mrcs {

namespace fs = std::filesystem;

std::string flag_text(const nlohmann::json& value) {
    if (value.is_string()) return value.get<std::string>();
    if (value.is_array()) {
        std::string s;
        for (const nlohmann::json& v : value) s += (s.empty() ? "" : ",") + flag_text(v);
        return s;
    }
    return value.dump();
}

namespace {

class StudyReader {
public:
    explicit StudyReader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw Error(file_ + ": " + where + (where.empty() ? "" : ": ") + what);
    }

    // The values a sweep key takes: a non-empty list, or the integers from..to.
    std::vector<nlohmann::json> sweep_values(const std::string& where, const std::string& key,
                                             const nlohmann::json& v) const {
        std::vector<nlohmann::json> values;
        if (v.is_array()) {
            values.assign(v.begin(), v.end());
        } else if (v.is_object() && v.size() == 2 && v.contains("from") && v.contains("to") &&
                   v["from"].is_number_integer() && v["to"].is_number_integer()) {
            for (int64_t i = v["from"].get<int64_t>(); i <= v["to"].get<int64_t>(); ++i) values.emplace_back(i);
        } else {
            fail(where, "sweep '" + key + "' must be a list or {\"from\": A, \"to\": B} with whole numbers");
        }
        if (values.empty()) fail(where, "sweep '" + key + "' expands to nothing");
        return values;
    }

    // `{key}` in the id replaced by the run's value of key.
    std::string substitute(const std::string& where, const std::string& id, const nlohmann::json& flags) const {
        std::string out;
        for (size_t i = 0; i < id.size();) {
            if (id[i] != '{') {
                out += id[i++];
                continue;
            }
            const size_t close = id.find('}', i);
            if (close == std::string::npos) fail(where, "id '" + id + "' has an unclosed '{'");
            const std::string key = id.substr(i + 1, close - i - 1);
            if (!flags.contains(key)) fail(where, "id '" + id + "' names {" + key + "}, which the run does not set");
            out += flag_text(flags[key]);
            i = close + 1;
        }
        if (out.empty() || out.find('/') != std::string::npos || out[0] == '.')
            fail(where, "id '" + out + "' is not a plain file name");
        return out;
    }

    Study read(const nlohmann::json& doc) const {
        if (!doc.is_object()) fail("", "a study is a JSON object with \"output\", \"defaults\" and \"runs\"");
        for (const auto& [key, value] : doc.items())
            if (key != "output" && key != "defaults" && key != "runs")
                fail("", "unknown key '" + key + "' (a study has \"output\", \"defaults\" and \"runs\")");
        Study study;
        study.file = file_;
        study.folder = fs::path(file_).parent_path().string();
        const nlohmann::json output = doc.value("output", nlohmann::json(fs::path(file_).stem().string()));
        if (!output.is_string() || output.get<std::string>().empty()) fail("output", "must be a folder name");
        study.output = (fs::path(study.folder) / output.get<std::string>()).lexically_normal().string();
        const nlohmann::json defaults = doc.value("defaults", nlohmann::json::object());
        if (!defaults.is_object()) fail("defaults", "must be an object of render flags");
        if (!doc.contains("runs") || !doc["runs"].is_array() || doc["runs"].empty())
            fail("runs", "must be a non-empty list");
        std::map<std::string, size_t> index;
        for (size_t r = 0; r < doc["runs"].size(); ++r) {
            const nlohmann::json& run = doc["runs"][r];
            std::string where = "run " + std::to_string(r);
            if (!run.is_object()) fail(where, "must be an object");
            if (!run.contains("id") || !run["id"].is_string()) fail(where, "needs an \"id\" string");
            where += " (\"" + run["id"].get<std::string>() + "\")";
            nlohmann::json flags = defaults;
            std::string reference;
            nlohmann::json sweep = nlohmann::json::object();
            for (const auto& [key, value] : run.items()) {
                if (key == "id") continue;
                if (key == "reference") {
                    if (!value.is_string()) fail(where, "reference must be the id of an earlier run");
                    reference = value.get<std::string>();
                } else if (key == "sweep") {
                    if (!value.is_object() || value.empty()) fail(where, "sweep must be an object of lists");
                    sweep = value;
                } else {
                    flags[key] = value;
                }
            }
            for (const auto& [key, value] : sweep.items())
                if (run.contains(key) || key == "id" || key == "reference" || key == "sweep")
                    fail(where, "'" + key + "' is both set and swept");
            // The cartesian product, the first sweep key varying slowest.
            std::vector<nlohmann::json> expanded{flags};
            for (const auto& [key, value] : sweep.items()) {
                std::vector<nlohmann::json> next;
                for (const nlohmann::json& base : expanded)
                    for (const nlohmann::json& v : sweep_values(where, key, value)) {
                        next.push_back(base);
                        next.back()[key] = v;
                    }
                expanded = std::move(next);
            }
            for (const nlohmann::json& f : expanded) {
                StudyRun sr{substitute(where, run["id"].get<std::string>(), f), f, reference, {}};
                for (const auto& [key, value] : defaults.items())
                    if (!run.contains(key) && !sweep.contains(key)) sr.defaulted.push_back(key);
                if (index.count(sr.id)) fail(where, "id '" + sr.id + "' is used twice");
                if (!reference.empty() && !index.count(reference))
                    fail(where, "reference '" + reference + "' is not the id of an earlier run");
                index[sr.id] = study.runs.size();
                study.runs.push_back(std::move(sr));
            }
        }
        return study;
    }

private:
    std::string file_;
};

}  // namespace

Study expand_study(const nlohmann::json& doc, const std::string& file) { return StudyReader(file).read(doc); }

Study read_study(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open the study file");
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
        throw Error(path + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
    }
    return expand_study(doc, path);
}

nlohmann::json result_row(const StudyRun& run, const nlohmann::json& report) {
    nlohmann::json row = {{"id", run.id}, {"reference", run.reference}};
    row["scene"] = run.flags.value("scene", report.value("scene", ""));
    row["width"] = report["width"];
    row["height"] = report["height"];
    row.update(report["parameters"]);
    row["vpls"] = report["vpls"];
    row["shadow_rays"] = report["shadow_rays"]["total"];
    const nlohmann::json& t = report["timings"];
    for (const char* phase : {"load", "bvh", "vpls", "rows", "clustering", "columns", "total"})
        row[std::string("time_") + phase] = t[phase];
    row["time_gather"] = t.value("gather", 0.0);  // absent from reports written before it was timed
    row["time_compensation"] = t.value("compensation", 0.0);  // reports from before --bias-compensation have none
    row["time_render"] = t["rows"].get<double>() + t["clustering"].get<double>() + t["columns"].get<double>();
    if (report.contains("error")) {
        for (const char* key : {"relative_rmse", "relmse", "mean_relative_error", "max_abs_error", "pixels_compared",
                                "pixels_excluded", "mean_test", "mean_reference"})
            row[key] = report["error"][key];
        // Against a sparse reference (docs/DESIGN.md section 15) alone.
        for (const char* key : {"pixels_sampled", "relative_rmse_se", "relmse_se", "mean_relative_error_se"})
            if (report["error"].contains(key)) row[key] = report["error"][key];
    }
    return row;
}

namespace {

// A CSV cell: the RGB means (mean_test, mean_reference) as the mean of their channels, lists
// joined by commas, strings quoted where they must be.
std::string csv_cell(const std::string& key, const nlohmann::json& v) {
    if (v.is_null()) return "";
    if (key == "mean_test" || key == "mean_reference") {
        double sum = 0.0;
        for (const nlohmann::json& x : v) sum += x.get<double>();
        return nlohmann::json(sum / v.size()).dump();
    }
    const std::string s = flag_text(v);
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
}

}  // namespace

void write_results(const std::string& output, const std::vector<nlohmann::json>& rows) {
    std::vector<std::string> columns;
    std::set<std::string> seen;
    for (const nlohmann::json& row : rows)
        if (!row.is_null())
            for (const auto& [key, value] : row.items())
                if (seen.insert(key).second) columns.push_back(key);
    // nlohmann orders keys alphabetically: put the id, the parameters, the counts, the timings and
    // the errors in that order instead.
    auto rank = [](const std::string& key) {
        if (key == "id") return 0;
        if (key == "reference") return 1;
        if (key == "vpls" || key == "shadow_rays") return 3;
        if (key.rfind("time_", 0) == 0) return 4;
        static const std::set<std::string> errors = {
            "relative_rmse",   "relmse",         "mean_relative_error", "max_abs_error",    "pixels_compared",
            "pixels_excluded", "mean_test",      "mean_reference",      "pixels_sampled",   "relative_rmse_se",
            "relmse_se",       "mean_relative_error_se"};
        return errors.count(key) ? 5 : 2;
    };
    std::stable_sort(columns.begin(), columns.end(),
                     [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
    std::string csv;
    for (size_t c = 0; c < columns.size(); ++c) csv += (c ? "," : "") + columns[c];
    csv += "\n";
    nlohmann::json all = nlohmann::json::array();
    for (const nlohmann::json& row : rows) {
        if (row.is_null()) continue;
        for (size_t c = 0; c < columns.size(); ++c)
            csv += (c ? "," : "") + csv_cell(columns[c], row.contains(columns[c]) ? row[columns[c]] : nlohmann::json());
        csv += "\n";
        all.push_back(row);
    }
    write_atomically((fs::path(output) / "results.csv").string(), [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << csv;
        if (!out.flush()) throw Error(output + "/results.csv: cannot write");
    });
    write_json((fs::path(output) / "results.json").string(), all);
}

}  // namespace mrcs
