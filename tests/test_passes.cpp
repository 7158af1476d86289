// Progressive passes (docs/DESIGN.md section 17): a K-pass image is the mean of its K single renders
// to the bit, for any thread count, resumed or not; its noise figure matches the spread of
// independent runs; its error against the path tracer falls under one pass's floor.
#include "mrcs/passes.h"

#include "mrcs/compare.h"
#include "mrcs/method.h"
#include "mrcs/pipeline.h"
#include "mrcs/settings.h"
#include "mrcs/study_runner.h"
#include "mrcs/threading.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

namespace mrcs {
namespace {

namespace fs = std::filesystem;
using Flags = std::map<std::string, std::string>;

// The settings of `mrcs render` given these flags (a switch as "true"), on the Cornell box at 16 px.
RenderArgs args_of(const Flags& flags) {
    RenderArgs args;
    set_setting(args, *find_setting("scene"), test::scene_path("cornell_box"));
    Flags all = {{"width", "16"}, {"area-samples", "4"}, {"hemicube", "4"}};
    for (const auto& [k, v] : flags) all[k] = v;
    for (const auto& [name, text] : all) {
        if (name == "method") args.settings.method = text;
        else if (const Setting* s = find_setting(name)) set_setting(args, *s, text == "true" ? "true" : text);
        else args.settings.method_flags.set(name, text);
    }
    return args;
}

RenderResult render_with(const Flags& flags, RenderOutputs outputs = {}) {
    const RenderArgs args = args_of(flags);
    RenderCache cache;
    return render(args.settings, outputs, cache);
}

bool same_bits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Color)) == 0;
}

std::vector<Color> emission_of(const RenderResult& r) {
    for (const ImageLayer& l : r.layers)
        if (l.name == "emission") {
            std::vector<Color> e(l.data.size() / 3);
            std::memcpy(e.data(), l.data.data(), l.data.size() * sizeof(float));
            return e;
        }
    ADD_FAILURE() << "no emission layer";
    return {};
}

// The mean of the single renders of passes 0..K-1 (pass_settings), as PassSums defines it.
Image mean_of_singles(const Flags& flags, int passes) {
    const RenderArgs args = args_of(flags);
    const MethodEntry& method = find_method(args.settings.method);
    std::optional<PassSums> sums;
    for (int p = 0; p < passes; ++p) {
        RenderCache cache;
        const RenderResult r = render(pass_settings(args.settings, method, p), {}, cache);
        if (!sums) sums.emplace(r.image.width, r.image.height);
        sums->add(r.image, emission_of(r));
    }
    return sums->mean();
}

const std::vector<Flags>& every_vpl_method() {
    static const std::vector<Flags> cases = {
        {{"method", "full"}, {"bias-compensation", "true"}, {"clamp-decay", "0.25"}},
        {{"method", "mrcs"}, {"rows", "8"}, {"columns", "24"}, {"mrcs-seed", "7"}},
        {{"method", "mrcs"}, {"rows", "8"}, {"columns", "24"}, {"row-estimator", "block"}},
        {{"method", "random"}, {"columns", "30"}, {"jitter", "true"}},
        {{"method", "lightcuts"}, {"lightcuts-error", "0.05"}, {"lightcuts-seed", "3"}},
        {{"method", "lightslice"}, {"slices", "8"}, {"columns", "24"}, {"slice-columns", "30"}},
    };
    return cases;
}

TEST(Passes, KPassImageIsTheMeanOfItsSingleRendersForEveryVplMethod) {
    for (Flags flags : every_vpl_method()) {
        const Image singles = mean_of_singles(flags, 3);
        flags["passes"] = "3";
        const RenderResult r = render_with(flags);
        EXPECT_TRUE(same_bits(r.image, singles)) << flags["method"];
        EXPECT_EQ(r.report["passes"]["passes"], 3);
        EXPECT_EQ(r.report["passes"]["per_pass"].size(), 3u);
        EXPECT_EQ(r.report["passes"]["per_pass"][2]["seed"], 3);  // --seed 1 + pass 2
        EXPECT_TRUE(r.report["passes"]["relative_standard_error"].is_number()) << flags["method"];
        // The passes are independent draws: their mean is no single one of them.
        EXPECT_FALSE(same_bits(r.image, mean_of_singles(flags, 1))) << flags["method"];
    }
}

TEST(Passes, PassSettingsAdvanceEverySeedGivenAndShrinkTheClamp) {
    RenderArgs args = args_of({{"method", "mrcs"}, {"mrcs-seed", "10"}, {"seed", "5"}, {"clamp-decay", "0.25"}});
    const RenderSettings p = pass_settings(args.settings, find_method("mrcs"), 3);
    EXPECT_EQ(p.seed, 8u);
    EXPECT_EQ(p.method_flags.given().at("mrcs-seed"), "13");
    EXPECT_DOUBLE_EQ(p.clamp_distance, args.settings.clamp_distance / std::sqrt(2.0));  // 4^-0.25
    EXPECT_EQ(pass_settings(args.settings, find_method("mrcs"), 0).clamp_distance, args.settings.clamp_distance);
    EXPECT_FALSE(p.progressive());
    // Not given: --mrcs-seed follows --seed.
    args = args_of({{"method", "mrcs"}, {"seed", "5"}});
    EXPECT_EQ(pass_settings(args.settings, find_method("mrcs"), 2).method_flags.given().count("mrcs-seed"), 0u);
}

TEST(Passes, TheImageDoesNotDependOnTheThreadCount) {
    const Flags flags = {{"method", "mrcs"}, {"rows", "8"}, {"columns", "24"}, {"passes", "3"}, {"jitter", "true"}};
    Image one, two;
    {
        ThreadScope threads(1);
        one = render_with(flags).image;
    }
    {
        ThreadScope threads(2);
        two = render_with(flags).image;
    }
    EXPECT_TRUE(same_bits(one, two));
}

TEST(Passes, ResumingTwoPassesToFourIsTheFourPassRender) {
    const fs::path dir = fs::temp_directory_path() / ("mrcs_passes_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    Flags flags = {{"method", "random"}, {"columns", "30"}, {"jitter", "true"}, {"bias-compensation", "true"}};
    RenderOutputs out;
    out.exr = (dir / "two.exr").string();
    flags["passes"] = "2";
    RenderResult two = render_with(flags, out);
    write_render(two, out);
    flags["passes"] = "4";
    const RenderResult four = render_with(flags);
    Flags resumed_flags = flags;
    resumed_flags["resume"] = out.exr;
    const RenderResult resumed = render_with(resumed_flags);
    EXPECT_TRUE(same_bits(resumed.image, four.image));
    ASSERT_EQ(resumed.report["passes"]["per_pass"].size(), 4u);
    for (int p = 0; p < 4; ++p)
        for (const char* key : {"seed", "shadow_rays", "vpls"})
            EXPECT_EQ(resumed.report["passes"]["per_pass"][p][key], four.report["passes"]["per_pass"][p][key]) << key;
    EXPECT_EQ(resumed.report["passes"]["relative_standard_error"], four.report["passes"]["relative_standard_error"]);
    EXPECT_EQ(resumed.report["passes"]["per_pass"][3]["seed"], 4);
    // From one pass too (--passes 1: its EXR holds its one pass), which is the single render.
    RenderOutputs single_out;
    single_out.exr = (dir / "one.exr").string();
    flags["passes"] = "1";
    RenderResult one = render_with(flags, single_out);
    write_render(one, single_out);
    flags.erase("passes");
    EXPECT_TRUE(same_bits(one.image, render_with(flags).image));
    flags["passes"] = "4";
    flags["resume"] = single_out.exr;
    EXPECT_TRUE(same_bits(render_with(flags).image, four.image));
    // A setting that differs is refused by name, and so is a resume with nothing to add.
    Flags other = resumed_flags;
    other["columns"] = "31";
    try {
        render_with(other);
        ADD_FAILURE() << "a resume with another --columns was taken";
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--columns 30, not 31"), std::string::npos) << e.what();
    }
    other = resumed_flags;
    other["passes"] = "2";
    EXPECT_THROW(render_with(other), UsageError);
    fs::remove_all(dir);
}

// A study run asked for more passes than its EXR holds goes on from it: the 5-pass render's bytes.
TEST(Passes, AStudyExtendsItsProgressiveRunInsteadOfRenderingItAgain) {
    const fs::path dir = fs::temp_directory_path() / ("mrcs_passes_study_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto study = [&](int passes) {
        const nlohmann::json j = {
            {"output", (dir / "out").string()},
            {"defaults", {{"scene", test::scene_path("cornell_box")}, {"width", 16}, {"area-samples", 4}, {"hemicube", {4}}}},
            {"runs", {{{"id", "r"}, {"method", "random"}, {"columns", 20}, {"passes", passes}}}}};
        std::ofstream(dir / "study.json") << j.dump();
        run_study(parse_study((dir / "study.json").string()), {});
        return nlohmann::json::parse(std::ifstream(dir / "out" / "r.json"));
    };
    EXPECT_TRUE(study(2)["passes"]["resumed_from"].is_null());
    const nlohmann::json extended = study(5);
    EXPECT_EQ(extended["passes"]["resumed_from"], (dir / "out" / "r.exr").string());
    EXPECT_EQ(extended["passes"]["passes"], 5);
    const Image image = read_image((dir / "out" / "r.exr").string());
    EXPECT_TRUE(same_bits(image, render_with({{"method", "random"}, {"columns", "20"}, {"passes", "5"}}).image));
    fs::remove_all(dir);
}

TEST(Passes, TimeBudgetMakesAtLeastOnePassAndAtMostPasses) {
    const RenderResult r = render_with({{"method", "full"}, {"time-budget", "1e-9"}});
    EXPECT_EQ(r.report["passes"]["passes"], 1);
    const RenderResult capped = render_with({{"method", "full"}, {"time-budget", "1e9"}, {"passes", "2"}});
    EXPECT_EQ(capped.report["passes"]["passes"], 2);
}

TEST(Passes, RefusedWhereTheyMeanNothing) {
    EXPECT_THROW(render_with({{"method", "path"}, {"passes", "2"}}), Error);
    EXPECT_THROW(render_with({{"method", "mrcs"}, {"seeds", "2"}, {"passes", "2"}}), Error);
}

TEST(Passes, TheReportSaysWhatTheMeanConvergesTo) {
    const RenderResult clamped = render_with({{"method", "full"}, {"passes", "2"}});
    EXPECT_EQ(clamped.report["passes"]["converges_to"].get<std::string>().rfind("the clamped image", 0), 0u);
    EXPECT_FALSE(clamped.report["passes"]["notes"].empty());  // no --jitter: edges cannot converge
    const RenderResult compensated =
        render_with({{"method", "full"}, {"passes", "2"}, {"bias-compensation", "true"}, {"jitter", "true"}});
    EXPECT_EQ(compensated.report["passes"]["converges_to"].get<std::string>().rfind("the unclamped", 0), 0u);
    EXPECT_TRUE(compensated.report["passes"]["notes"].empty());
}

TEST(Passes, ObserverSeesEveryPassInOrderWithTheRunningMean) {
    RenderOutputs out;
    std::vector<int> seen;
    Image last;
    out.on_pass = [&](const PassUpdate& u) {
        seen.push_back(u.pass);
        EXPECT_EQ(u.planned, 3);
        EXPECT_EQ(u.stats["pass"], u.pass);
        last = u.mean;
    };
    const RenderResult r = render_with({{"method", "full"}, {"passes", "3"}}, out);
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2}));
    EXPECT_TRUE(same_bits(last, r.image));
}

// Over 64 independent 4-pass runs, the mean of the runs' squared noise figures (each from its own
// passes' spread) estimates the same relative variance as the spread of the runs' images does
// (measured: 0.059 +- 0.015 against 0.067 +- 0.024 over 16 runs; a noise figure without its 1/K
// is 4 x too large and fails).
TEST(Passes, NoiseFigureMatchesTheSpreadOverIndependentRuns) {
    const int runs = 64, passes = 4;
    std::vector<Image> images;
    std::vector<double> noise2;
    std::vector<Color> emission;
    for (int k = 0; k < runs; ++k) {
        const RenderResult r = render_with({{"method", "random"}, {"columns", "20"}, {"passes", std::to_string(passes)},
                                            {"seed", std::to_string(1000 + passes * k)}, {"jitter", "true"}});
        images.push_back(r.image);
        noise2.push_back(std::pow(r.report["passes"]["relative_standard_error"].get<double>(), 2));
        const std::vector<Color> e = emission_of(r);
        if (emission.empty()) emission = e;
        for (size_t p = 0; p < e.size(); ++p) emission[p] = glm::max(emission[p], e[p]);
    }
    double variance = 0.0, square = 0.0;
    for (size_t p = 0; p < emission.size(); ++p) {
        if (!is_black(emission[p])) continue;
        for (int c = 0; c < 3; ++c) {
            double mean = 0.0, m2 = 0.0;
            for (const Image& im : images) mean += im.pixels[p][c] / static_cast<double>(runs);
            for (const Image& im : images) m2 += std::pow(im.pixels[p][c] - mean, 2) / (runs - 1);
            variance += m2;
            square += mean * mean;
        }
    }
    const double spread = variance / square;  // the relative variance of one run's image
    double mean_noise2 = 0.0, sd = 0.0;
    for (double n : noise2) mean_noise2 += n / runs;
    for (double n : noise2) sd += std::pow(n - mean_noise2, 2) / (runs - 1);
    const double se_noise2 = std::sqrt(sd / runs);
    // The spread's own error: a variance from `runs` draws (chi-square with runs - 1 degrees).
    const double se_spread = spread * std::sqrt(2.0 / (runs - 1));

    EXPECT_LT(std::abs(mean_noise2 - spread), 3.0 * std::hypot(se_noise2, se_spread))
        << "noise figure^2 " << mean_noise2 << " +- " << se_noise2 << ", spread " << spread << " +- " << se_spread;
}

// Against a converged path tracer, the 1-pass error (averaged over seeds) is the floor of one VPL
// set; 16 passes with bias compensation and jitter go well under it.
TEST(Passes, ProgressiveErrorFallsUnderOnePassFloorAgainstThePathTracer) {
    const fs::path dir = fs::temp_directory_path() / ("mrcs_passes_ref_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    RenderOutputs ref_out;
    ref_out.exr = (dir / "path.exr").string();
    {
        RenderArgs args;
        set_setting(args, *find_setting("scene"), test::scene_path("cornell_box"));
        set_setting(args, *find_setting("width"), "16");
        set_setting(args, *find_setting("spp"), "2048");
        args.settings.method = "path";
        args.settings.method_flags.set("max-bounces", "1");
        RenderCache cache;
        RenderResult ref = render(args.settings, ref_out, cache);
        write_render(ref, ref_out);
    }
    RenderOutputs out;
    out.reference = ref_out.exr;
    double one = 0.0, many = 0.0;
    const int seeds = 3;
    for (int k = 0; k < seeds; ++k) {
        const Flags flags = {{"method", "full"}, {"bias-compensation", "true"}, {"jitter", "true"},
                             {"seed", std::to_string(100 * k + 1)}, {"passes", "16"}};
        const RenderResult r = render_with(flags, out);
        const nlohmann::json& per_pass = r.report["passes"]["per_pass"];
        one += per_pass[0]["error"]["relative_rmse"].get<double>() / seeds;
        many += per_pass[15]["error"]["relative_rmse"].get<double>() / seeds;
        EXPECT_DOUBLE_EQ(per_pass[15]["error"]["relative_rmse"].get<double>(), r.report["error"]["relative_rmse"].get<double>());
    }
    EXPECT_LT(many, 0.6 * one) << "1 pass " << one << ", 16 passes " << many;
    fs::remove_all(dir);
}

}  // namespace
}  // namespace mrcs
