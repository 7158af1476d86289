// Sparse converged references (docs/DESIGN.md section 15): path-traced over a stratified sample of
// pixels, and measured on those pixels alone.
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"
#include "mrcs/path_tracer.h"
#include "mrcs/pixel_blocks.h"
#include "mrcs/threading.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

void expect_refused(const std::string& args, const std::string& message) {
    const test::RunResult r = mrcs(args + " -o " + out_dir() + "/refused.exr");
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out_dir() + "/refused.exr"));
}

TEST(SparseReference, FlagsAreRefusedByName) {
    const std::string render = "render " + test::scene_path("cornell_box") + " --width 40 --height 32 ";
    expect_refused(render + "--method mrcs --pixels 10", "--pixels needs --method path");
    expect_refused(render + "--pixels 10", "--pixels needs --method path");  // full, the default
    expect_refused(render + "--method mrcs --pixel-seed 2", "--pixel-seed needs --method path");
    expect_refused(render + "--method path --pixel-seed 2", "--pixel-seed needs --pixels");
    expect_refused(render + "--method path --pixels 1281", "--pixels 1281 exceeds the 40x32 = 1280 pixels");
    expect_refused(render + "--method path --pixels 0", "--pixels");
    expect_refused(render + "--method path --pixels 2.5", "--pixels");
}

}  // namespace
}  // namespace mrcs
