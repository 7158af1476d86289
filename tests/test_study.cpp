// Study files (docs/DESIGN.md section 9): sweep expansion, id substitution, and every refused study.
#include "mrcs/study.h"

#include "mrcs/common.h"
#include "mrcs/study_runner.h"

#include "gltf_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace mrcs {
namespace {

using nlohmann::json;

Study expand(const json& doc) { return expand_study(doc, "studies/s.json"); }

TEST(Study, SweepsExpandToTheirCartesianProductWithIdsSubstituted) {
    const Study s = expand(json::parse(R"({
        "output": "out/t", "defaults": {"scene": "a.gltf", "width": 64},
        "runs": [{"id": "full", "method": "full"},
                 {"id": "m-{columns}-{phase1}-{hemicube}", "method": "mrcs", "reference": "full", "hemicube": [4, 8],
                  "sweep": {"columns": [50, 150], "phase1": [15, 45, 135]}},
                 {"id": "r{mrcs-seed}", "width": 32, "sweep": {"mrcs-seed": {"from": 3, "to": 5}}}]})"));
    EXPECT_EQ(s.output, "studies/out/t");
    EXPECT_EQ(s.folder, "studies");
    ASSERT_EQ(s.runs.size(), 1u + 6u + 3u);
    EXPECT_EQ(s.runs[0].id, "full");
    EXPECT_EQ(s.runs[0].flags, json::parse(R"({"scene": "a.gltf", "width": 64, "method": "full"})"));
    // The first sweep key varies slowest; defaults are under every run, the run's own keys win.
    const char* ids[] = {"m-50-15-4,8", "m-50-45-4,8", "m-50-135-4,8", "m-150-15-4,8", "m-150-45-4,8", "m-150-135-4,8"};
    for (int k = 0; k < 6; ++k) {
        EXPECT_EQ(s.runs[1 + k].id, ids[k]);
        EXPECT_EQ(s.runs[1 + k].reference, "full");
        EXPECT_EQ(s.runs[1 + k].flags["scene"], "a.gltf");
    }
    EXPECT_EQ(s.runs[4].flags["columns"], 150);
    EXPECT_EQ(s.runs[4].flags["phase1"], 15);
    EXPECT_EQ(s.runs[7].id, "r3");
    EXPECT_EQ(s.runs[9].id, "r5");
    EXPECT_EQ(s.runs[9].flags["width"], 32);
    EXPECT_EQ(s.runs[9].flags["mrcs-seed"], 5);
    EXPECT_NE(s.runs[7].identity(), s.runs[8].identity());
}

TEST(Study, WithoutAnOutputTheStudyWritesBesideItselfUnderItsName) {
    EXPECT_EQ(expand(json::parse(R"({"runs": [{"id": "a"}]})")).output, "studies/s");
}

// Each bad study is refused with a message naming the run and the key.
TEST(Study, BadStudiesAreRefusedNamingTheRunAndTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"([1, 2])", "a study is a JSON object"},
        {R"({"runs": []})", "runs: must be a non-empty list"},
        {R"({"runs": [{"id": "a"}], "extra": 1})", "unknown key 'extra'"},
        {R"({"runs": [{"method": "full"}]})", "run 0: needs an \"id\" string"},
        {R"({"runs": [{"id": 3}]})", "run 0: needs an \"id\" string"},
        {R"({"runs": [{"id": "a"}, {"id": "a"}]})", "run 1 (\"a\"): id 'a' is used twice"},
        {R"({"runs": [{"id": "a-{columns}", "sweep": {"columns": [1, 1]}}]})", "id 'a-1' is used twice"},
        {R"({"runs": [{"id": "a-{rows}"}]})", "run 0 (\"a-{rows}\"): id 'a-{rows}' names {rows}, which the run does not set"},
        {R"({"runs": [{"id": "a", "sweep": {"columns": []}}]})", "run 0 (\"a\"): sweep 'columns' expands to nothing"},
        {R"({"runs": [{"id": "a", "sweep": {"columns": {"from": 5, "to": 4}}}]})", "sweep 'columns' expands to nothing"},
        {R"({"runs": [{"id": "a", "sweep": {"columns": 5}}]})", "sweep 'columns' must be a list"},
        {R"({"runs": [{"id": "a", "columns": 5, "sweep": {"columns": [1]}}]})", "'columns' is both set and swept"},
        {R"({"runs": [{"id": "a", "reference": "b"}, {"id": "b"}]})", "reference 'b' is not the id of an earlier run"},
        {R"({"runs": [{"id": "a", "reference": "nowhere"}]})", "run 0 (\"a\"): reference 'nowhere' is not the id of an earlier run"},
        {R"({"runs": [{"id": "a", "reference": 1}]})", "reference must be the id of an earlier run"},
        {R"({"runs": [{"id": "../a"}]})", "id '../a' is not a plain file name"},
    };
    for (const auto& [doc, message] : cases) {
        try {
            expand(json::parse(doc));
            ADD_FAILURE() << "accepted: " << doc;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what() << "\n  expected: " << message;
            EXPECT_EQ(std::string(e.what()).rfind("studies/s.json: ", 0), 0u) << e.what();
        }
    }
}

TEST(Study, ResultRowsCarryTheParametersTimingsAndErrors) {
    const StudyRun run{"m", json::parse(R"({"scene": "a.gltf", "method": "mrcs"})"), "full"};
    const json report = json::parse(R"({
        "scene": "/abs/a.gltf", "width": 8, "height": 4, "parameters": {"method": "mrcs", "columns": 50},
        "vpls": 100, "shadow_rays": {"rows": 10, "columns": 20, "total": 30},
        "timings": {"load": 1, "bvh": 2, "vpls": 3, "rows": 0.5, "clustering": 0.25, "columns": 0.125, "total": 7},
        "error": {"relative_rmse": 0.01, "relmse": 0.001, "mean_relative_error": 0.02, "max_abs_error": 0.3,
                  "pixels_compared": 30, "pixels_excluded": 2, "mean_test": [1, 2, 3], "mean_reference": [1, 2, 4]}})");
    const json row = result_row(run, report);
    EXPECT_EQ(row["scene"], "a.gltf");  // as the study wrote it
    EXPECT_EQ(row["columns"], 50);
    EXPECT_EQ(row["shadow_rays"], 30);
    EXPECT_EQ(row["time_render"], 0.875);
    EXPECT_EQ(row["time_load"], 1);
    EXPECT_EQ(row["relative_rmse"], 0.01);
    EXPECT_EQ(row["pixels_excluded"], 2);
    EXPECT_EQ(row["reference"], "full");
    json without = report;
    without.erase("error");
    EXPECT_FALSE(result_row(run, without).contains("relative_rmse"));
}

// Every study the repository ships parses as `mrcs batch --list` checks it: each run's flags are
// ones mrcs render takes, in range (an office reference at 1.5 million spp was refused only when
// its batch started).
TEST(Study, EveryShippedStudyParses) {
    size_t studies = 0;
    for (const auto& entry : std::filesystem::directory_iterator(MRCS_STUDIES_DIR)) {
        if (entry.path().extension() != ".json") continue;
        ++studies;
        try {
            EXPECT_FALSE(parse_study(entry.path().string()).runs.empty()) << entry.path();
        } catch (const Error& e) {
            ADD_FAILURE() << e.what();
        }
    }
    EXPECT_GE(studies, 10u);
}

// A run is checked at its size before any run renders: the scene's extras.image_size read from its
// header (.gltf or .glb) when the run gives none, and the error names the run.
TEST(Study, ARunIsCheckedAtTheScenesOwnSizeNamingTheRun) {
    test::GltfWriter w = test::lit_quad();
    w.doc["scenes"][0]["extras"]["image_size"] = {8, 6};
    const std::string dir = (std::filesystem::temp_directory_path() / "mrcs_tests" / "study_size").string();
    std::filesystem::create_directories(dir);
    for (const std::string& scene : {w.write("sized_quad"), w.write_glb("sized_quad")}) {
        for (int rows : {48, 49}) {
            const std::string path = dir + "/study.json";
            std::ofstream(path) << json{{"output", "out"},
                                        {"defaults", {{"scene", scene}}},
                                        {"runs", {{{"id", "m"}, {"method", "mrcs"}, {"rows", rows}}}}}.dump();
            if (rows == 48) {
                EXPECT_EQ(parse_study(path).runs.size(), 1u) << scene;
                continue;
            }
            try {
                parse_study(path);
                ADD_FAILURE() << "accepted: " << scene;
            } catch (const UsageError& e) {
                EXPECT_EQ(std::string(e.what()), path + ": run \"m\": --rows 49 exceeds the 8x6 = 48 pixels");
            }
        }
    }
}

}  // namespace
}  // namespace mrcs
