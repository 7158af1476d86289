// Sparse converged references (docs/DESIGN.md section 15): path-traced over a stratified sample of
// pixels, and measured on those pixels alone.
#include "mrcs/compare.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"
#include "mrcs/rng.h"
#include "mrcs/path_tracer.h"
#include "mrcs/pixel_blocks.h"
#include "mrcs/threading.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace mrcs {
namespace {

std::string out_dir() { return test::out_dir("sparse_reference"); }
test::RunResult mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }

TEST(SparseReference, OnePixelInEachCellOfTheGridKeyedByTheSeed) {
    for (auto [w, h, n] : {std::tuple{64, 48, 100}, {512, 512, 4096}, {13, 200, 40}, {7, 5, 35}}) {
        const std::vector<PixelBlock> cells = make_block_grid(w, h, n, "--pixels");
        const std::vector<uint32_t> pixels = stratified_pixels(w, h, n, 7, "--pixels");
        ASSERT_EQ(pixels.size(), static_cast<size_t>(n));
        for (size_t i = 0; i < cells.size(); ++i) {
            const int x = static_cast<int>(pixels[i] % w), y = static_cast<int>(pixels[i] / w);
            EXPECT_TRUE(x >= cells[i].x0 && x < cells[i].x1 && y >= cells[i].y0 && y < cells[i].y1) << i;
        }
        EXPECT_EQ(std::set<uint32_t>(pixels.begin(), pixels.end()).size(), pixels.size());
        EXPECT_EQ(stratified_pixels(w, h, n, 7, "--pixels"), pixels);
        if (n < w * h) EXPECT_NE(stratified_pixels(w, h, n, 8, "--pixels"), pixels);
    }
    // 512 x 512 in 4096 cells: 64 bands of 64 cells of 8 x 8 pixels.
    for (const PixelBlock& c : make_block_grid(512, 512, 4096, "--pixels")) {
        EXPECT_EQ(c.width(), 8);
        EXPECT_EQ(c.height(), 8);
    }
    EXPECT_THROW(stratified_pixels(4, 4, 17, 1, "--pixels"), Error);
    EXPECT_THROW(stratified_pixels(4, 4, 0, 1, "--pixels"), Error);
}

// Each pixel's paths are keyed by (seed, pixel), not by where the pixel is in the list traced.
TEST(SparseReference, TracedPixelsEqualTheWholeRendersBitForBit) {
    ThreadScope threads(0);
    const Scene scene = load_gltf(test::scene_path("cornell_box"));
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 24, 20);
    PathTracerOptions o;
    o.spp = 4;
    o.max_bounces = 2;
    o.seed = 3;
    const PathTracerResult whole = render_path_traced(tracer, camera, o, false);
    ASSERT_EQ(whole.radiance.size(), 24u * 20u);
    const std::vector<uint32_t> pixels = stratified_pixels(24, 20, 37, 5, "--pixels");
    o.pixels = &pixels;
    const PathTracerResult sparse = render_path_traced(tracer, camera, o, false);
    ASSERT_EQ(sparse.radiance.size(), pixels.size());
    size_t lit = 0;
    for (size_t i = 0; i < pixels.size(); ++i) {
        ASSERT_EQ(sparse.radiance[i], whole.radiance[pixels[i]]) << "pixel " << pixels[i];
        ASSERT_EQ(sparse.emission[i], whole.emission[pixels[i]]) << "pixel " << pixels[i];
        lit += sparse.radiance[i].x > 0.0;
    }
    EXPECT_GT(lit, pixels.size() / 2);
    EXPECT_LT(sparse.rays, whole.rays / 5);
}

TEST(SparseReference, TheExrIsTheWholeImageWithASampledLayerAndTheReportCountsIt) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    const std::string args = "render " + scene + " --width 40 --height 32 --method path --spp 2 --seed 4";
    ASSERT_EQ(mrcs(args + " -o " + dir + "/whole.exr").status, 0);
    ASSERT_EQ(mrcs(args + " --pixels 50 --pixel-seed 3 -o " + dir + "/sparse.exr").status, 0);
    const Image whole = read_image(dir + "/whole.exr"), sparse = read_image(dir + "/sparse.exr");
    const std::optional<Image> sampled = read_image_layer(dir + "/sparse.exr", "sampled");
    const std::optional<Image> emission = read_image_layer(dir + "/sparse.exr", "emission");
    const std::optional<Image> whole_emission = read_image_layer(dir + "/whole.exr", "emission");
    ASSERT_TRUE(sampled && emission && whole_emission);
    EXPECT_FALSE(read_image_layer(dir + "/whole.exr", "sampled"));
    size_t traced = 0;
    for (size_t p = 0; p < sparse.pixels.size(); ++p) {
        const Color s = sampled->pixels[p];
        ASSERT_TRUE(s == Color(1.0f) || s == Color(0.0f)) << p;
        if (s.r == 1.0f) {
            ++traced;
            EXPECT_EQ(sparse.pixels[p], whole.pixels[p]) << p;
            EXPECT_EQ(emission->pixels[p], whole_emission->pixels[p]) << p;
        } else {
            EXPECT_EQ(sparse.pixels[p], Color(0.0f)) << p;
        }
    }
    EXPECT_EQ(traced, 50u);
    const nlohmann::json report = nlohmann::json::parse(test::bytes(dir + "/sparse.json"));
    EXPECT_EQ(report["pixels_sampled"], 50);
    EXPECT_EQ(report["parameters"]["pixels"], 50);
    EXPECT_EQ(report["parameters"]["pixel-seed"], 3);
    const nlohmann::json whole_report = nlohmann::json::parse(test::bytes(dir + "/whole.json"));
    EXPECT_FALSE(whole_report.contains("pixels_sampled"));
    EXPECT_FALSE(whole_report["parameters"].contains("pixels"));
    // Without --pixel-seed the pixels are keyed by --seed.
    ASSERT_EQ(mrcs(args + " --pixels 50 -o " + dir + "/default.exr").status, 0);
    EXPECT_EQ(nlohmann::json::parse(test::bytes(dir + "/default.json"))["parameters"]["pixel-seed"], 4);
}

// The sampled pixels as a selection image: 1 where sampled.
Image sample_mask(int width, int height, const std::vector<uint32_t>& pixels) {
    Image mask(width, height);
    for (uint32_t p : pixels) mask.pixels[p] = Color(1.0f);
    return mask;
}

// Relative RMSE over a stratified sample of pixels estimates the whole image's, within its standard
// error. A synthetic 64 x 64 image with a known error field: a smooth reference and a test off by
// an independent relative error of standard deviation 0.1 per pixel and channel (uniform, no long
// tail), measured on 256 pixels (one per 4 x 4 cell) for pixel seeds 1..32. Were the sample
// estimate normal with the stated SE, it would lie within one SE of the whole image's value with
// probability 0.68 and within two with 0.95 (taking the stratified sample as simple random
// overstates the SE, so if anything more). Thresholds: within one SE on at least 16 of 32 seeds
// (binomial(32, 0.68) gives fewer with probability 1%) and within two on at least 27 (binomial(32,
// 0.95): 0.5%). An SE 4 times too small covers 20% and 38% instead and fails both by far
// (binomial(32, 0.2) reaches 16 with probability 1e-4, binomial(32, 0.38) 27 with 1e-7): checked
// below. (Where a few pixels carry most of the squared error the SE is not this reliable:
// docs/DESIGN.md section 15.)
TEST(SparseReference, SampledRelativeRmseLiesWithinItsStandardErrorOfTheWholeImages) {
    const int w = 64, h = 64;
    Image reference(w, h), test(w, h);
    Rng rng(17);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Color y_ref(0.2f + 0.8f * x / w, 0.5f + 0.4f * std::sin(0.1f * y), 1.0f - 0.7f * y / h);
            reference.at(x, y) = y_ref;
            for (int c = 0; c < 3; ++c)
                test.at(x, y)[c] = y_ref[c] * (1.0f + 0.1f * std::sqrt(3.0f) * (2.0f * rng.uniform() - 1.0f));
        }
    const ErrorMetrics whole = compare_images(test, reference);
    ASSERT_FALSE(whole.sample);
    ASSERT_NEAR(whole.relative_rmse, 0.1, 0.01);

    int within_one = 0, within_two = 0, within_one_quarter = 0, within_two_quarter = 0;
    for (uint64_t seed = 1; seed <= 32; ++seed) {
        const Image mask = sample_mask(w, h, stratified_pixels(w, h, 256, seed, "--pixels"));
        const ErrorMetrics m = compare_images(test, reference, {nullptr, &mask, true});
        ASSERT_TRUE(m.sample);
        EXPECT_EQ(m.sample->pixels_sampled, 256u);
        EXPECT_EQ(m.pixels_compared, 256u);
        const double off = std::abs(m.relative_rmse - whole.relative_rmse), se = m.sample->relative_rmse_se;
        ASSERT_GT(se, 0.0);
        ASSERT_LT(se, 0.1 * m.relative_rmse);
        within_one += off <= se;
        within_two += off <= 2 * se;
        within_one_quarter += off <= se / 4;
        within_two_quarter += off <= 2 * se / 4;
    }
    std::printf("within one SE on %d of 32 pixel seeds, two on %d; with SE / 4: %d, %d\n", within_one, within_two,
                within_one_quarter, within_two_quarter);
    auto covers = [](int one, int two) { return one >= 16 && two >= 27; };
    EXPECT_TRUE(covers(within_one, within_two));
    EXPECT_FALSE(covers(within_one_quarter, within_two_quarter));
}

TEST(SparseReference, TheOtherStandardErrorsAreTheSpreadOfTheirPixelTermsOverRootN) {
    // Four sampled pixels of a known error field: relative error 0.1, 0.2, 0.3, 0.4 on every channel.
    Image reference(4, 2, Color(1.0f)), test = reference, mask(4, 2);
    for (int x = 0; x < 4; ++x) {
        test.at(x, 0) = Color(1.0f + 0.1f * (x + 1));
        mask.at(x, 0) = Color(1.0f);
    }
    test.at(0, 1) = Color(5.0f);  // not sampled: left out
    const ErrorMetrics m = compare_images(test, reference, {nullptr, &mask, true});
    ASSERT_TRUE(m.sample);
    EXPECT_EQ(m.sample->pixels_sampled, 4u);
    EXPECT_EQ(m.pixels_compared, 4u);
    // Errors 0.1..0.4: mean 0.25, standard deviation sqrt(0.05 / 3), over sqrt(4).
    EXPECT_NEAR(m.mean_relative_error, 0.25, 1e-6);
    EXPECT_NEAR(m.sample->mean_relative_error_se, std::sqrt(0.05 / 3) / 2, 1e-6);
    // relMSE per pixel: e^2 / 1.01; relative RMSE sqrt(sum 3 e^2 / 12) by the delta method.
    const double e2[4] = {0.01, 0.04, 0.09, 0.16};
    double mean = 0.0, sq = 0.0;
    for (double v : e2) mean += v / 1.01 / 4;
    for (double v : e2) sq += (v / 1.01 - mean) * (v / 1.01 - mean);
    EXPECT_NEAR(m.relmse, mean, 1e-6);
    EXPECT_NEAR(m.sample->relmse_se, std::sqrt(sq / 3 / 4), 1e-6);
    const double r = 0.075, sum_d2 = 9 * (0.065 * 0.065 + 0.035 * 0.035 + 0.015 * 0.015 + 0.085 * 0.085);
    EXPECT_NEAR(m.relative_rmse, std::sqrt(r), 1e-6);
    EXPECT_NEAR(m.sample->relative_rmse_se, std::sqrt(sum_d2 / 12) / 3 / (2 * std::sqrt(r)), 1e-6);
    // The same selection, not a sample: the whole image's keys alone.
    EXPECT_FALSE(compare_images(test, reference, {nullptr, &mask}).sample);
}

void expect_refused(const std::string& args, const std::string& message) {
    const test::RunResult r = mrcs(args + " -o " + out_dir() + "/refused.exr");
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out_dir() + "/refused.exr"));
}

TEST(SparseReference, FlagsAreRefusedByName) {
    const std::string render = "render " + test::scene_path("cornell_box") + " --width 40 --height 32 ";
    expect_refused(render + "--method mrcs --pixels 10", "--pixels is not read by --method mrcs (it is read by path)");
    expect_refused(render + "--pixels 10", "--pixels is not read by --method full (it is read by path)");  // full, the default
    expect_refused(render + "--method mrcs --pixel-seed 2", "--pixel-seed is not read by --method mrcs (it is read by path)");
    expect_refused(render + "--method path --pixel-seed 2", "--pixel-seed needs --pixels");
    expect_refused(render + "--method path --pixels 1281", "--pixels 1281 exceeds the 40x32 = 1280 pixels");
    expect_refused(render + "--method path --pixels 0", "--pixels");
    expect_refused(render + "--method path --pixels 2.5", "--pixels");
    expect_refused(render + "--method path --pixels 10 --edge-spp 4", "--edge-spp does not go with --pixels");
}

nlohmann::json compare_json(const std::string& test, const std::string& reference) {
    const test::RunResult r = mrcs("compare " + test + " " + reference + " --json");
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
}

std::set<std::string> keys(const nlohmann::json& j) {
    std::set<std::string> k;
    for (const auto& [key, value] : j.items()) k.insert(key);
    return k;
}

// compare, --reference and a study against a sparse reference measure its sampled pixels, with
// standard errors; against a whole reference the keys are as they always were.
TEST(SparseReference, CompareRenderAndBatchMeasureOnTheSampledPixels) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    const std::string size = " --width 40 --height 32";
    ASSERT_EQ(mrcs("render " + scene + size + " --method path --spp 16 --pixels 200 -o " + dir + "/sparse.exr").status, 0);
    ASSERT_EQ(mrcs("render " + scene + size + " --method path --spp 16 -o " + dir + "/whole.exr").status, 0);
    ASSERT_EQ(mrcs("render " + scene + size + " --method mrcs --rows 30 --columns 60 -o " + dir + "/test.exr").status, 0);
    const nlohmann::json sparse = compare_json(dir + "/test.exr", dir + "/sparse.exr");
    EXPECT_EQ(sparse["pixels_sampled"], 200);
    EXPECT_EQ(sparse["pixels_compared"].get<int>() + sparse["pixels_excluded"].get<int>(), 200);
    EXPECT_GT(sparse["pixels_excluded"].get<int>(), 0);  // the light is in view
    for (const char* key : {"relative_rmse", "relmse", "mean_relative_error"}) {
        const double se = sparse[std::string(key) + "_se"].get<double>();
        EXPECT_GT(se, 0.0) << key;
        EXPECT_LT(se, sparse[key].get<double>()) << key;
    }
    EXPECT_FALSE(sparse.contains("max_abs_error_se"));
    const std::set<std::string> whole_keys = {"relative_rmse", "relmse", "mean_relative_error", "max_abs_error",
                                              "pixels_compared", "pixels_excluded", "pixels_nonfinite", "mean_test",
                                              "mean_reference", "test", "reference", "emitters_excluded"};
    EXPECT_EQ(keys(compare_json(dir + "/test.exr", dir + "/whole.exr")), whole_keys);
    const test::RunResult text = mrcs("compare " + dir + "/test.exr " + dir + "/sparse.exr");
    EXPECT_NE(text.out.find("sampled              200 pixels"), std::string::npos) << text.out;

    // --reference: the report's error is compare's.
    ASSERT_EQ(mrcs("render " + scene + size + " --method mrcs --rows 30 --columns 60 --reference " + dir +
                   "/sparse.exr -o " + dir + "/measured.exr").status, 0);
    nlohmann::json error = nlohmann::json::parse(test::bytes(dir + "/measured.json"))["error"];
    for (const char* key : {"pixels_sampled", "relative_rmse", "relative_rmse_se", "relmse_se", "mean_relative_error_se"})
        EXPECT_EQ(error[key], sparse[key]) << key;

    // A study whose reference run is sparse: its rows carry the sample's keys.
    std::ofstream(dir + "/study.json") << R"({"output": "out", "defaults": {"scene": ")" + scene +
                                               R"(", "width": 40, "height": 32},
        "runs": [{"id": "ref", "method": "path", "spp": 16, "pixels": 200},
                 {"id": "m", "method": "mrcs", "rows": 30, "columns": 60, "reference": "ref"}]})";
    std::filesystem::remove_all(dir + "/out");  // a study resumes: not another ISA's runs of this test
    const test::RunResult batch = mrcs("batch " + dir + "/study.json");
    ASSERT_EQ(batch.status, 0) << batch.err;
    const nlohmann::json rows = nlohmann::json::parse(test::bytes(dir + "/out/results.json"));
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[1]["pixels_sampled"], 200);
    EXPECT_EQ(rows[1]["relative_rmse_se"], sparse["relative_rmse_se"]);
    EXPECT_EQ(rows[0]["pixels"], 200);
    EXPECT_NE(test::bytes(dir + "/out/results.csv").find("relative_rmse_se"), std::string::npos);
}

}  // namespace
}  // namespace mrcs
