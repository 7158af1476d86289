// --method lightcuts end to end (docs/DESIGN.md section 13): the registry's flags, report and cut map,
// and the exact limit against the full render.
#include "mrcs/image_io.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace mrcs {
namespace {

std::string out_dir() { return test::out_dir("lightcuts_method"); }
test::RunResult mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }
nlohmann::json report(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

const std::string kCornell = " --width 24 --height 20 --area-samples 8 ";

TEST(LightcutsMethod, ErrorZeroWritesTheFullRendersImage) {
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    ASSERT_EQ(mrcs("render " + scene + kCornell + "--method full -o " + d + "/full.exr").status, 0);
    ASSERT_EQ(mrcs("render " + scene + kCornell + "--method lightcuts --lightcuts-error 0 --max-cut 100000 -o " + d +
                   "/cut.exr")
                  .status,
              0);
    EXPECT_EQ(test::bytes(d + "/cut.exr"), test::bytes(d + "/full.exr"));
    EXPECT_EQ(report(d + "/cut.json")["shadow_rays"]["total"], report(d + "/full.json")["shadow_rays"]["total"]);
}

TEST(LightcutsMethod, ReportsItsCutsAndParametersAndDrawsTheCutMap) {
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    ASSERT_EQ(mrcs("render " + scene + kCornell + "--method lightcuts --cut-map " + d + "/cuts.png -o " + d + "/cut.exr")
                  .status,
              0);
    const nlohmann::json j = report(d + "/cut.json");
    EXPECT_EQ(j["method"], "lightcuts");
    EXPECT_EQ(j["parameters"]["lightcuts-error"], 0.02);
    EXPECT_EQ(j["parameters"]["max-cut"], 1000);
    EXPECT_EQ(j["parameters"]["lightcuts-seed"], 1);
    EXPECT_GT(j["lightcuts"]["cut_size"]["mean"].get<double>(), 1.0);
    EXPECT_LE(j["lightcuts"]["cut_size"]["max"].get<double>(), 1000.0);
    EXPECT_GT(j["lightcuts"]["nodes_per_tree"]["oriented"].get<int>(), 1);
    EXPECT_GT(test::bytes(d + "/cuts.png").size(), 100u);
}

TEST(LightcutsMethod, TakesBiasCompensationAndRefusesOthersFlags) {
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    EXPECT_EQ(mrcs("render " + scene + kCornell + "--method lightcuts --bias-compensation -o " + d + "/b.exr").status, 0);
    const test::RunResult bad = mrcs("render " + scene + kCornell + "--method lightcuts --lightcuts-error 2 -o " + d +
                                     "/x.exr");
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.err.find("--lightcuts-error"), std::string::npos) << bad.err;
    const test::RunResult wrong = mrcs("render " + scene + kCornell + "--method full --max-cut 10 -o " + d + "/y.exr");
    EXPECT_NE(wrong.status, 0);
    EXPECT_NE(wrong.err.find("--max-cut is not read by --method full (it is read by lightcuts)"), std::string::npos) << wrong.err;
}

}  // namespace
}  // namespace mrcs
