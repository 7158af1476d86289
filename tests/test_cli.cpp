// The mrcs command line end to end: outputs, determinism across thread counts, errors.
#include "mrcs/false_colour.h"
#include "mrcs/image_io.h"

#include "command_line.h"
#include "gltf_writer.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <unistd.h>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

using test::bytes;
using test::RunResult;

std::string out_dir() { return test::out_dir("cli"); }

// Runs `mrcs ARGS`, capturing its output.
RunResult mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }

void expect_clean_failure(const std::string& args, const std::string& fragment) {
    const RunResult r = mrcs(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

const std::string kSmall = " --width 40 --height 32 --area-samples 16 --hemicube 4 --levels 2 --jitter";

TEST(Cli, OneAndTwoThreadsGiveByteIdenticalExrs) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    const std::string path = " --width 40 --height 32 --method path";  // kSmall but for the VPL flags
    for (const std::string& method :
         {kSmall + " --method full", path, kSmall + " --method mrcs --rows 30 --columns 60",
          kSmall + " --method full --edge-spp 5", path + " --edge-spp 5",
          kSmall + " --method mrcs --rows 30 --columns 60 --row-estimator block --edge-spp 5"}) {
        const std::string args = "render " + scene + " --spp 2" + method;
        ASSERT_EQ(mrcs(args + " --threads 1 -o " + dir + "/t1.exr").status, 0);
        ASSERT_EQ(mrcs(args + " --threads 2 -o " + dir + "/t2.exr").status, 0);
        const std::string a = bytes(dir + "/t1.exr"), b = bytes(dir + "/t2.exr");
        EXPECT_GT(a.size(), 1000u);
        EXPECT_EQ(a, b) << method;
    }
}

TEST(Cli, RenderWritesFiniteExrPngAndAReportWithTheContractKeys) {
    const std::string dir = out_dir();
    for (const char* scene : {"cornell_box", "holed_wall"}) {
        const std::string exr = dir + "/" + scene + ".exr";
        ASSERT_EQ(mrcs("render " + test::scene_path(scene) + kSmall + " --overlay " + dir + "/overlay.png --aovs -o " + exr).status, 0);
        const Image image = read_image(exr);
        EXPECT_EQ(image.width, 40);
        EXPECT_EQ(image.height, 32);
        EXPECT_TRUE(image.all_finite());
        EXPECT_GT(image.mean().x, 0.0);
        EXPECT_TRUE(fs::is_regular_file(dir + "/" + scene + ".png"));
        EXPECT_TRUE(fs::is_regular_file(dir + "/overlay.png"));
        const nlohmann::json r = nlohmann::json::parse(bytes(dir + "/" + scene + ".json"));
        for (const char* key : {"scene", "width", "height", "method", "parameters", "seed", "threads", "vpls",
                                "vpls_per_level", "shadow_rays", "timings", "mrays_per_s"})
            EXPECT_TRUE(r.contains(key)) << key;
        for (const char* key : {"rows", "columns", "total"}) EXPECT_TRUE(r["shadow_rays"].contains(key)) << key;
        for (const char* key : {"load", "bvh", "vpls", "gather", "rows", "clustering", "columns", "total"})
            EXPECT_TRUE(r["timings"].contains(key)) << key;
        EXPECT_EQ(r["vpls_per_level"].size(), 3u);
        EXPECT_GT(r["shadow_rays"]["total"].get<double>(), 0.0);
        EXPECT_TRUE(std::isfinite(r["mrays_per_s"].get<double>()));
    }
}

TEST(Cli, MrcsReportsItsPhasesAndWritesItsData) {
    const std::string dir = out_dir();
    ASSERT_EQ(mrcs("render " + test::scene_path("cornell_box") + kSmall + " --method mrcs --rows 20 --columns 50 --seeds 3"
                   " --row-estimator block --block-samples all --overlay " + dir + "/reps.png --rows-out " + dir +
                   "/R.npy --clusters-out " + dir + "/clusters.json -o " + dir + "/mrcs.exr").status, 0);
    const nlohmann::json r = nlohmann::json::parse(bytes(dir + "/mrcs.json"));
    EXPECT_EQ(r["mrcs"]["rows"], 20);
    EXPECT_EQ(r["mrcs"]["clusters"]["total"], 50);
    EXPECT_EQ(r["mrcs"]["clusters"]["phase1"].get<int>() + r["mrcs"]["clusters"]["phase2"].get<int>(), 50);
    EXPECT_EQ(r["parameters"]["phase1"], 33);
    EXPECT_GT(r["shadow_rays"]["rows"].get<double>(), 0.0);
    EXPECT_GT(r["shadow_rays"]["columns"].get<double>(), 0.0);
    ASSERT_EQ(r["seeds"]["relative_rmse"].size(), 3u);
    EXPECT_GT(r["seeds"]["mean"].get<double>(), 0.0);
    const nlohmann::json c = nlohmann::json::parse(bytes(dir + "/clusters.json"));
    EXPECT_EQ(c["representatives"].size(), 50u);
    EXPECT_EQ(c["cluster_of_vpl"].size(), r["vpls"].get<size_t>());
    // R.npy: a 64-byte-aligned header and 20 x VPLs x 3 floats.
    EXPECT_EQ(fs::file_size(dir + "/R.npy") % 4, 0u);
    EXPECT_GE(fs::file_size(dir + "/R.npy"), 64 + 20 * r["vpls"].get<size_t>() * 3 * 4);
}

TEST(Cli, MatrixWritesAOrRefusesPastTheGuard) {
    const std::string dir = out_dir();
    const std::string base = "matrix " + test::scene_path("cornell_box") + " --width 8 --height 6 --area-samples 4 --hemicube 2";
    ASSERT_EQ(mrcs(base + " --out " + dir + "/A.npy").status, 0);
    EXPECT_GT(fs::file_size(dir + "/A.npy"), 48u * 3 * 4);
    expect_clean_failure(base + " --max-matrix-bytes 1000 --out " + dir + "/A2.npy", "over --max-matrix-bytes 1000");
    EXPECT_FALSE(fs::exists(dir + "/A2.npy"));
}

TEST(Cli, PathTracerOutputIsFinite) {
    const std::string exr = out_dir() + "/path.exr";
    ASSERT_EQ(mrcs("render " + test::scene_path("holed_wall") + " --width 32 --height 20 --method path --spp 4 --max-bounces 3 -o " + exr).status, 0);
    const Image image = read_image(exr);
    EXPECT_TRUE(image.all_finite());
    EXPECT_GT(image.mean().x, 0.0);
}

TEST(Cli, CompareOfAnImageWithItselfIsZero) {
    const std::string dir = out_dir(), exr = dir + "/same.exr";
    ASSERT_EQ(mrcs("render " + test::scene_path("cornell_box") + kSmall + " -o " + exr).status, 0);
    const RunResult same = mrcs("compare " + exr + " " + exr + " --json --error-map " + dir + "/err.png");
    ASSERT_EQ(same.status, 0);
    const nlohmann::json j = nlohmann::json::parse(same.out);
    EXPECT_EQ(j["relative_rmse"], 0.0);
    EXPECT_EQ(j["max_abs_error"], 0.0);
    EXPECT_EQ(read_image(dir + "/err.png").height, 32 + kScaleBarRows + kScaleLabelRows);  // with its scale bar
    // Against a different render the error is positive.
    ASSERT_EQ(mrcs("render " + test::scene_path("cornell_box") + kSmall + " --seed 2 -o " + dir + "/other.exr").status, 0);
    const nlohmann::json k = nlohmann::json::parse(mrcs("compare " + dir + "/other.exr " + exr + " --json").out);
    EXPECT_GT(k["relative_rmse"].get<double>(), 0.0);
}

// An 8 x 8 EXR of one colour, with an emission layer (black but where `emitter` says) and, at
// pixel (3, 2), a NaN in green unless nan is false.
std::string write_flat_exr(const std::string& path, float value, bool nan, bool emitter = false) {
    Image image(8, 8, Color(value));
    if (nan) image.at(3, 2).g = NAN;
    write_exr(path, image, {ImageLayer{"emission", 3, std::vector<float>(8 * 8 * 3, emitter ? 1.0f : 0.0f)}});
    return path;
}

TEST(Cli, CompareRefusesNonFiniteDataNamingTheImageUnlessAllowed) {
    const std::string dir = out_dir();
    const std::string nan = write_flat_exr(dir + "/nan.exr", 0.5f, true), test = write_flat_exr(dir + "/test.exr", 0.55f, false),
                      nan_test = write_flat_exr(dir + "/nan_test.exr", 0.55f, true),
                      ref = write_flat_exr(dir + "/ref.exr", 0.5f, false);
    const std::string message = " image has 1 of 64 pixels NaN or infinite (--allow-nonfinite counts them and leaves them out)";
    expect_clean_failure("compare " + test + " " + nan, "the reference" + message);
    expect_clean_failure("compare " + nan_test + " " + ref, "the test" + message);
    for (const std::string& pair : {test + " " + nan, nan_test + " " + ref}) {
        const RunResult r = mrcs("compare " + pair + " --allow-nonfinite --json");
        ASSERT_EQ(r.status, 0) << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["pixels_nonfinite"], 1);
        EXPECT_EQ(j["pixels_compared"], 63);
        EXPECT_NEAR(j["relative_rmse"].get<double>(), 0.1, 1e-6) << pair;
        EXPECT_EQ(mrcs("compare " + pair + " --allow-nonfinite").out.find("nan"), std::string::npos);
    }
    // A render measured against a reference with a NaN: the same refusal, and the same count allowed.
    const std::string render = "render " + test::scene_path("cornell_box") + " --width 8 --height 8 --area-samples 4 "
                               "--hemicube 2 --reference " + nan + " -o " + dir + "/r.exr";
    expect_clean_failure(render, "the reference" + message);
    ASSERT_EQ(mrcs(render + " --allow-nonfinite").status, 0);
    const nlohmann::json report = nlohmann::json::parse(bytes(dir + "/r.json"));
    EXPECT_EQ(report["error"]["pixels_nonfinite"], 1);
    EXPECT_TRUE(std::isfinite(report["error"]["relative_rmse"].get<double>()));
}

TEST(Cli, CompareOfNoPixelOrOfIntegerImagesIsAnError) {
    const std::string dir = out_dir();
    const std::string lit = write_flat_exr(dir + "/lit.exr", 0.5f, false, true);
    expect_clean_failure("compare " + lit + " " + lit, "no pixel to compare: of the 64 selected, 64 see an emitter");
    write_png(dir + "/a.png", 2, 2, std::vector<uint8_t>(12, 128));
    expect_clean_failure("compare " + dir + "/a.png " + dir + "/a.png", "a.png: its pixels are uint8 integers");
    expect_clean_failure("compare " + lit + " " + dir + "/a.png", "a.png: its pixels are uint8 integers");
}

// DESIGN section 5's case: the path tracer at 64 samples a pixel sees part of the light in pixels
// where the 1-spp full render's emission layer is black; left out where either image sees an
// emitter, its error is a few percent, not 200%.
TEST(Cli, PathAgainstAFullReferenceLeavesOutWhereEitherSeesAnEmitter) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box"), size = " --width 24 --height 24";
    ASSERT_EQ(mrcs("render " + scene + size + " --method full -o " + dir + "/full.exr").status, 0);
    const RunResult path = mrcs("render " + scene + size + " --method path --spp 64 --max-bounces 1 --reference " + dir +
                                "/full.exr -o " + dir + "/path.exr");
    ASSERT_EQ(path.status, 0) << path.err;
    const nlohmann::json error = nlohmann::json::parse(bytes(dir + "/path.json"))["error"];
    const Image reference_emission = *read_image_layer(dir + "/full.exr", "emission");
    const long reference_emitters = std::count_if(reference_emission.pixels.begin(), reference_emission.pixels.end(),
                                                  [](const Color& c) { return c != Color(0.0f); });
    EXPECT_GT(error["pixels_excluded"].get<long>(), reference_emitters);  // the path render's own emitters too
    EXPECT_LT(error["relative_rmse"].get<double>(), 0.3);
    EXPECT_EQ(error["emitters_excluded"], true);
    const nlohmann::json compared = nlohmann::json::parse(mrcs("compare " + dir + "/path.exr " + dir + "/full.exr --json").out);
    EXPECT_EQ(compared["relative_rmse"], error["relative_rmse"]);
    EXPECT_EQ(compared["pixels_excluded"], error["pixels_excluded"]);
}

TEST(Cli, BadInputFailsWithOneClearLine) {
    const std::string dir = out_dir();
    expect_clean_failure("render /nonexistent.gltf -o " + dir + "/x.exr", "/nonexistent.gltf: cannot open file");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --camera 3 -o " + dir + "/x.exr", "--camera 3 out of range");
    expect_clean_failure("render " + test::scene_path("holed_wall") + " --camera top -o " + dir + "/x.exr",
                         "'top': no camera of that name (cameras: 0 'right part (left part hidden)', 1 'through the holes')");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --hemicube 5 -o " + dir + "/x.exr", "odd");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --width 8 -o /nonexistent/dir/x.exr", "does not exist");
    expect_clean_failure("compare " + dir + "/missing.exr " + dir + "/missing.exr", "missing.exr: cannot open file");
}

// Every error is one line "mrcs: error: ...", with nothing on stdout: status 2 for a usage error (the
// parser's and the library's checks of a flag's value), 1 for a failure; a mistyped command or flag
// names the nearest one.
void expect_error(const std::string& args, int status, const std::string& fragment) {
    const RunResult r = mrcs(args);
    EXPECT_EQ(r.status, status) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("mrcs: error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << args << "\n" << r.err << "  expected: " << fragment;
    EXPECT_EQ(r.out, "") << args;
}

TEST(Cli, EveryErrorIsOneLineWithStatusTwoForUsageAndOneForAFailure) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box") + " --width 16 -o " + dir + "/x.exr";
    expect_error("rendr " + scene, 2, "unknown command 'rendr' (did you mean render?)");
    expect_error("", 2, "a command is required: render, compare, batch");
    expect_error("--verison", 2, "unknown flag --verison for mrcs (did you mean --version?)");
    expect_error("render " + scene + " --widht 16", 2, "unknown flag --widht for mrcs render (did you mean --width?)");
    expect_error("render " + scene + " --colums=50", 2, "unknown flag --colums for mrcs render (did you mean --columns?)");
    expect_error("methods --jsn", 2, "unknown flag --jsn for mrcs methods (did you mean --json?)");
    expect_error("render " + scene + " stray", 2, "unexpected argument 'stray' for mrcs render");
    expect_error("render", 2, "scene is required (mrcs render --help)");
    expect_error("render " + scene + " --height", 2, "--height needs a value (mrcs render --help)");
    expect_error("render " + scene + " --width nan", 2, "--width: 'nan' is not a whole number in [1, 65536]");
    // The library's own checks of a flag's value: a method's flag, a flag another method takes.
    expect_error("render " + scene + " --method mrcs --phase1-method best", 2, "--phase1-method: 'best' is not one of");
    expect_error("render " + scene + " --method full --seeds 3", 2, "--seeds is not read by --method full (it is read by mrcs or lightslice)");
    expect_error("render " + scene + " --method mrcs", 2, "--rows 300 exceeds the 16x16 = 256 pixels");
    // Failures: the input or the machine, not the wording.
    expect_error("render " + dir + "/none.gltf -o " + dir + "/x.exr", 1, "none.gltf: cannot open file");
    expect_error("compare " + dir + "/none.exr " + dir + "/none.exr", 1, "none.exr: cannot open file");
    EXPECT_FALSE(fs::exists(dir + "/x.exr"));
}

// Outputs are checked before anything is loaded: with a scene that does not exist, only a check
// made first can name the output.
TEST(Cli, OutputsAreRefusedBeforeAnyWork) {
    const std::string dir = out_dir(), missing = "render " + dir + "/none.gltf --width 16 ";
    fs::remove_all(dir + "/files");
    fs::create_directories(dir + "/files");
    const std::string f = dir + "/files/";
    expect_error(missing + "-o " + f + "x.png", 2, "-o " + f + "x.png: the EXR (float RGB with its emission layer and AOVs) must be a .exr file");
    expect_error(missing + "-o " + f + "x.exr --png " + f + "x.jpg", 2, "--png " + f + "x.jpg: a PNG image must be a .png file");
    expect_error(missing + "-o " + f + "x.exr --report " + f + "x.txt", 2, "--report " + f + "x.txt: a JSON report must be a .json file (or - for standard output)");
    expect_error(missing + "-o " + f + "x.exr --overlay " + f + "o.exr", 2, "--overlay " + f + "o.exr: a PNG image must be a .png file");
    expect_error(missing + "-o " + f, 2, "-o " + f + ": is a folder");
    expect_error(missing + "-o " + dir + "/no/such/x.exr", 1, "-o " + dir + "/no/such/x.exr: the folder " + dir + "/no/such does not exist");
    expect_error(missing + "--method lightcuts --cut-map " + dir + "/no/c.png -o " + f + "x.exr", 1, "--cut-map " + dir + "/no/c.png: the folder");
    expect_error(missing + "--method mrcs --rows 20 --rows-out " + f + "R.json -o " + f + "x.exr", 2, "--rows-out " + f + "R.json: a NumPy array must be a .npy file");
    // A 6-channel render to a PNG is refused before it renders.
    expect_error("render " + test::scene_path("cornell_box") + " --width 16 -o " + f + "w.png", 2, "-o " + f + "w.png: the EXR");
    for (const auto& entry : fs::directory_iterator(f)) ADD_FAILURE() << "written: " << entry.path();
}

// --report - writes the report to standard output, and nothing else goes there.
TEST(Cli, AReportToStandardOutputIsTheOnlyThingThere) {
    const std::string dir = out_dir();
    fs::remove(dir + "/-");
    const RunResult r = test::run_mrcs("render " + test::scene_path("cornell_box") + " --width 16 --levels 1 -o " + dir +
                                           "/r.exr --report -", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json report = nlohmann::json::parse(r.out);
    EXPECT_EQ(report["width"], 16);
    EXPECT_EQ(report["outputs"]["report"], "-");
    EXPECT_EQ(report["outputs"]["exr"], dir + "/r.exr");
    EXPECT_NE(r.err.find("wrote " + dir + "/r.exr, " + dir + "/r.png, -"), std::string::npos) << r.err;  // the summary
    EXPECT_TRUE(fs::is_regular_file(dir + "/r.exr"));
    EXPECT_FALSE(fs::exists(dir + "/r.json"));
    EXPECT_FALSE(fs::exists("-"));
    EXPECT_FALSE(fs::exists(dir + "/-"));
}

// A device cannot take a temporary file renamed over it: /dev/null is written directly, and takes
// the PNG and the report too, which default to the device itself.
TEST(Cli, DevNullTakesEveryOutput) {
    const RunResult r = mrcs("render " + test::scene_path("cornell_box") + " --width 16 --levels 1 -o /dev/null");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("wrote /dev/null, /dev/null, /dev/null"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::is_character_file("/dev/null"));
    for (const auto& entry : fs::directory_iterator("/dev"))
        EXPECT_EQ(entry.path().filename().string().find(".null.tmp"), std::string::npos) << entry.path();
}

TEST(Cli, MethodsListsItsColumnsAligned) {
    const RunResult r = mrcs("methods");
    ASSERT_EQ(r.status, 0) << r.err;
    std::istringstream in(r.out);
    size_t summary_column = std::string::npos, flag_column = std::string::npos, methods = 0, flags = 0;
    for (std::string line; std::getline(in, line);) {
        if (line[0] != ' ') {  // a method: its name, then its summary
            const size_t at = line.find_first_not_of(' ', line.find(' '));
            if (summary_column == std::string::npos) summary_column = at;
            EXPECT_EQ(at, summary_column) << line;
            ++methods;
            continue;
        }
        const size_t at = line.find("--");  // a flag, under the summary, then what it takes
        EXPECT_EQ(at, summary_column) << line;
        const size_t allowed = line.find_first_not_of(' ', line.find(' ', at));
        if (flag_column == std::string::npos) flag_column = allowed;
        EXPECT_EQ(allowed, flag_column) << line;
        ++flags;
    }
    EXPECT_EQ(methods, 6u);
    EXPECT_GT(flags, 10u);
}

// A file without lights is refused, unless the command line gives it a sky; then the report
// counts the lights by kind and the sky's pixels are emission.
TEST(Cli, ASceneWithoutLightsRendersOnlyUnderASky) {
    const std::string dir = out_dir();
    test::GltfWriter w;
    w.mesh(test::kQuad, w.indices(test::kQuadIndices), w.material({0.5f, 0.5f, 0.5f}));
    w.camera({0.5f, 0.5f, 3.0f});
    const std::string scene = w.write("unlit"), small = " --width 16 --env-lights 16 --env-grid 2";
    expect_clean_failure("render " + scene + small + " -o " + dir + "/x.exr", "no light");
    expect_clean_failure("render " + scene + " --width 16 --method path -o " + dir + "/x.exr", "no light");
    const RunResult r = mrcs("render " + scene + small + " --env-color 1,2,3 -o " + dir + "/sky.exr");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(bytes(dir + "/sky.json"));
    EXPECT_EQ(j["lights"], (nlohmann::json{{"area", 0}, {"point", 0}, {"spot", 0}, {"directional", 0}, {"env", 1}}));
    EXPECT_EQ(j["vpls_per_level"][0], 16);
    EXPECT_EQ(j["parameters"]["env-color"], (nlohmann::json{1.0, 2.0, 3.0}));
    EXPECT_EQ(j["parameters"]["env-lights"], 16);
    // The corner pixel misses the quad and sees the sky, in the image and its emission layer.
    const Image image = read_image(dir + "/sky.exr");
    const std::optional<Image> emission = read_image_layer(dir + "/sky.exr", "emission");
    ASSERT_TRUE(emission.has_value());
    EXPECT_EQ(image.at(0, 0), Color(1, 2, 3));
    EXPECT_EQ(emission->at(0, 0), Color(1, 2, 3));
    EXPECT_EQ(emission->at(8, 8), Color(0.0f));  // the quad
    EXPECT_GT(image.at(8, 8).r, 0.0f);
}

// The shipped sun-and-sky and many-light scenes render with the full method and MRCS; MRCS's error
// against the full render (sky and emitters left out) is moderate; a sky run is the same for 1 and
// 2 threads.
TEST(Cli, AtriumAndOfficeRenderWithFullAndMrcs) {
    const std::string dir = out_dir();
    struct Case { std::string name, flags; };
    for (const Case& c : {Case{"atrium", " --env " + std::string(MRCS_SCENES_DIR) + "/sky.hdr --env-lights 128 --sun-grid 32"},
                          Case{"office", " --area-samples 1 --hemicube 2"}}) {
        const std::string base = "render " + test::scene_path(c.name) + c.flags + " --width 64 --height 36 --levels 1";
        const std::string full = dir + "/" + c.name + "_full.exr";
        ASSERT_EQ(mrcs(base + " --threads 1 -o " + full).status, 0) << c.name;
        ASSERT_EQ(mrcs(base + " --threads 2 -o " + dir + "/two.exr").status, 0) << c.name;
        EXPECT_EQ(bytes(full), bytes(dir + "/two.exr")) << c.name;
        const RunResult r = mrcs(base + " --method mrcs --rows 100 --columns 600 --reference " + full + " -o " + dir + "/" + c.name + "_mrcs.exr");
        ASSERT_EQ(r.status, 0) << r.err;
        const nlohmann::json j = nlohmann::json::parse(bytes(dir + "/" + c.name + "_mrcs.json"));
        const double error = j["error"]["relative_rmse"].get<double>();
        EXPECT_GT(error, 0.0) << c.name;
        EXPECT_LT(error, 0.3) << c.name;
        EXPECT_GT(j["error"]["pixels_excluded"].get<int>(), 20) << c.name;  // the sky or the ceiling panels
    }
    const nlohmann::json atrium = nlohmann::json::parse(bytes(dir + "/atrium_full.json"));
    EXPECT_EQ(atrium["lights"], (nlohmann::json{{"area", 0}, {"point", 0}, {"spot", 0}, {"directional", 1}, {"env", 1}}));
    const nlohmann::json office = nlohmann::json::parse(bytes(dir + "/office_full.json"));
    EXPECT_EQ(office["lights"], (nlohmann::json{{"area", 208}, {"point", 0}, {"spot", 4}, {"directional", 0}, {"env", 0}}));
}

TEST(Cli, SkyFlagsAreChecked) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box") + " --width 8 -o " + dir + "/x.exr";
    // Refused by the flag parser, with the flag's name first, as a usage error.
    auto refused = [&](const std::string& flags, const std::string& start) {
        const RunResult r = mrcs("render " + scene + " " + flags);
        EXPECT_EQ(r.status, 2) << flags;
        EXPECT_EQ(r.err.rfind("mrcs: error: " + start, 0), 0u) << r.err;
        EXPECT_FALSE(fs::exists(dir + "/x.exr"));
    };
    refused("--env-color 1,nan,1", "--env-color:");
    refused("--env-color 1,-1,1", "--env-color:");
    refused("--env-color 1,1", "--env-color:");
    refused("--env-scale inf --env-color 1,1,1", "--env-scale:");
    refused("--env-lights 0 --env-color 1,1,1", "--env-lights:");
    refused("--env-grid 0 --env-color 1,1,1", "--env-grid:");
    refused("--sun-grid 0", "--sun-grid:");
    expect_clean_failure("render " + scene + " --env " + dir + "/none.hdr", "none.hdr");
    expect_clean_failure("render " + scene + " --env " + dir + "/none.hdr --env-color 1,1,1",
                         "--env and --env-color exclude each other");
}

TEST(Cli, CamerasByIndexOrNameAndADefaultOneWithout) {
    const std::string dir = out_dir(), scene = test::scene_path("holed_wall"), small = " --width 16 --levels 0";
    ASSERT_EQ(mrcs("render " + scene + small + " --camera 1 -o " + dir + "/index.exr").status, 0);
    ASSERT_EQ(mrcs("render " + scene + small + " --camera 'through the holes' -o " + dir + "/name.exr").status, 0);
    EXPECT_EQ(bytes(dir + "/index.exr"), bytes(dir + "/name.exr"));

    test::GltfWriter no_camera;
    no_camera.mesh(test::kQuad, no_camera.indices(test::kQuadIndices), no_camera.material({0.5f, 0.5f, 0.5f}, {1, 1, 1}));
    const RunResult r = mrcs("render " + no_camera.write("no_camera") + small + " -o " + dir + "/default.exr");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: " + fs::temp_directory_path().string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no camera: using a default camera framing the scene"), std::string::npos) << r.err;
}

TEST(Cli, AFailedRunLeavesNoPartialFile) {
    const std::string dir = out_dir();
    fs::remove(dir + "/never.exr");
    EXPECT_NE(mrcs("render " + test::scene_path("cornell_box") + " --hemicube 5 -o " + dir + "/never.exr").status, 0);
    EXPECT_FALSE(fs::exists(dir + "/never.exr"));
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

// A study file in the test's folder; returns its path.
std::string write_study(const std::string& dir, const nlohmann::json& study) {
    const std::string path = dir + "/study.json";
    std::ofstream(path) << study.dump(2);
    return path;
}

nlohmann::json small_study(const std::string& output) {
    return {{"output", output},
            {"defaults", {{"scene", test::scene_path("cornell_box")}, {"width", 40}, {"height", 32}, {"area-samples", 16},
                          {"hemicube", {4}}, {"jitter", true}, {"materials", "lambert"}}},  // the draws its errors assert on
            {"runs", nlohmann::json::parse(R"([
                {"id": "full", "method": "full"},
                {"id": "mrcs-{columns}", "method": "mrcs", "rows": 30, "reference": "full", "sweep": {"columns": [20, 320]}},
                {"id": "random", "method": "random", "columns": 80, "reference": "full", "overlay": true}])")}};
}

// The lines of a CSV file, each without the cells of the columns whose name starts with time_.
std::vector<std::string> csv_without_timings(const std::string& path) {
    std::istringstream in(bytes(path));
    std::vector<std::string> lines;
    std::vector<bool> keep;
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream cs(line);
        for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
        if (keep.empty())
            for (const std::string& c : cells) keep.push_back(c.rfind("time_", 0) != 0);
        std::string kept;
        for (size_t i = 0; i < cells.size(); ++i)
            if (i < keep.size() && keep[i]) kept += cells[i] + ",";
        lines.push_back(kept);
    }
    return lines;
}

TEST(Cli, BatchRendersEveryRunAsRenderWouldAndTabulatesThem) {
    const std::string dir = out_dir();
    fs::remove_all(dir + "/out");
    ASSERT_EQ(mrcs("batch " + write_study(dir, small_study("out"))).status, 0);
    // A study run is the render command with the same flags: the same bytes.
    ASSERT_EQ(mrcs("render " + test::scene_path("cornell_box") + " --width 40 --height 32 --area-samples 16 --hemicube 4"
                   " --jitter --materials lambert --method mrcs --rows 30 --columns 320 -o " + dir + "/alone.exr").status, 0);
    EXPECT_EQ(bytes(dir + "/out/mrcs-320.exr"), bytes(dir + "/alone.exr"));
    EXPECT_TRUE(fs::is_regular_file(dir + "/out/random_overlay.png"));
    // Runs reuse the scene, the VPLs and the gather points they share.
    const nlohmann::json second = nlohmann::json::parse(bytes(dir + "/out/mrcs-20.json"));
    EXPECT_EQ(second["reused"], nlohmann::json::parse(R"(["scene", "vpls", "gather_points"])"));
    EXPECT_EQ(second["timings"]["vpls"], 0.0);
    EXPECT_EQ(second["timings"]["gather"], 0.0);
    EXPECT_GT(nlohmann::json::parse(bytes(dir + "/out/full.json"))["timings"]["gather"].get<double>(), 0.0);
    // results.json: a row per run with its parameters, counts, timings and errors.
    const nlohmann::json rows = nlohmann::json::parse(bytes(dir + "/out/results.json"));
    ASSERT_EQ(rows.size(), 4u);
    EXPECT_EQ(rows[0]["id"], "full");
    EXPECT_FALSE(rows[0].contains("relative_rmse"));
    for (int i = 1; i < 4; ++i) {
        EXPECT_GT(rows[i]["relative_rmse"].get<double>(), 0.0) << i;
        EXPECT_EQ(rows[i]["reference"], "full");
        EXPECT_EQ(rows[i]["vpls"], rows[0]["vpls"]);
        EXPECT_GT(rows[i]["pixels_excluded"].get<int>(), 0);  // the light is in view
        for (const char* key : {"time_load", "time_bvh", "time_vpls", "time_gather", "time_rows", "time_clustering", "time_columns",
                                "time_total", "time_render", "shadow_rays", "columns", "mrcs-seed", "area-samples"})
            EXPECT_TRUE(rows[i].contains(key)) << key;
    }
    EXPECT_EQ(rows[2]["columns"], 320);
    EXPECT_EQ(rows[2]["row-estimator"], "point");
    EXPECT_FALSE(rows[3].contains("row-estimator"));  // random has no rows
    // More columns, less error (MRCS at 320 against 20 on the same VPLs and rows: at 80 against 20 one
    // seed's draw can go either way, MRCS's error having a heavy tail at so few clusters).
    EXPECT_LT(rows[2]["relative_rmse"].get<double>(), rows[1]["relative_rmse"].get<double>());
    const std::vector<std::string> csv = csv_without_timings(dir + "/out/results.csv");
    ASSERT_EQ(csv.size(), 5u);
    EXPECT_EQ(csv[0].rfind("id,reference,", 0), 0u) << csv[0];
}

// A study's sky map, like its scene, is a path relative to the study file.
TEST(Cli, AStudysSkyIsFoundBesideIt) {
    const std::string dir = out_dir();
    fs::copy_file(std::string(MRCS_SCENES_DIR) + "/sky.hdr", dir + "/sky.hdr", fs::copy_options::overwrite_existing);
    const nlohmann::json study = {
        {"output", "out"},
        {"defaults", {{"scene", test::scene_path("cornell_box")}, {"width", 8}, {"levels", 0}, {"env-lights", 8}}},
        {"runs", {{{"id", "sky"}, {"env", "sky.hdr"}}}}};
    const RunResult r = mrcs("batch " + write_study(dir, study));
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(bytes(dir + "/out/sky.json"));
    EXPECT_EQ(j["parameters"]["env"], dir + "/sky.hdr");
    EXPECT_EQ(j["vpls_per_level"][0], 64 + 8);  // the area light's samples and the sky suns
}

TEST(Cli, BadStudiesAreRefusedBeforeAnythingRuns) {
    const std::string dir = out_dir();
    const std::pair<nlohmann::json, std::string> cases[] = {
        {{{"id", "a"}, {"colums", 50}}, "run \"a\": unknown key 'colums'"},
        {{{"id", "a"}, {"jitter", 1}}, "run \"a\": 'jitter' must be true or false"},
        {{{"id", "a"}, {"width", {40, 50}}}, "run \"a\": 'width' must be a number or a string, not array"},
        {{{"id", "a"}, {"columns", "many"}}, "run \"a\": --columns"},
        {{{"id", "a"}, {"rows", 300}}, "run \"a\": --rows is not read by --method full (it is read by mrcs)"},
        {{{"id", "a-{levels}"}, {"method", "path"}, {"sweep", {{"levels", {1, 2}}}}},
         "run \"a-1\": --levels is not read by --method path (it is read by full, mrcs, random, lightcuts or lightslice)"},
        {{{"id", "a"}, {"method", "fast"}}, "run \"a\": --method"},
        {{{"id", "a"}, {"clamp-distance", "nan"}}, "run \"a\": --clamp-distance"},
        {{{"id", "a"}, {"output", "x.exr"}}, "run \"a\": 'output' is set by the study"},
        {{{"id", "a"}, {"scene", "missing.gltf"}}, "run \"a\": scene"},
        {{{"id", "a"}, {"reference", "b"}}, "reference 'b' is not the id of an earlier run"},
        {{{"id", "a-{columns}"}, {"sweep", {{"columns", nlohmann::json::array()}}}}, "sweep 'columns' expands to nothing"},
    };
    for (const auto& [bad, message] : cases) {
        nlohmann::json study = small_study("refused");
        study["runs"].push_back(bad);  // after three good runs: nothing may run
        fs::remove_all(dir + "/refused");
        expect_clean_failure("batch " + write_study(dir, study), message);
        EXPECT_FALSE(fs::exists(dir + "/refused")) << message;
    }
}

// A run that passes the study's reading but that its render would refuse is refused, by id, by
// --list and before the first run renders: at the run's size, with its method made.
TEST(Cli, ABatchRefusesABadRunByIdBeforeAnyRunRenders) {
    const std::string dir = out_dir();
    const std::pair<nlohmann::json, std::string> cases[] = {
        {{{"id", "m"}, {"method", "mrcs"}}, "run \"m\": --rows 300 exceeds the 16x16 = 256 pixels"},
        {{{"id", "s"}, {"method", "full"}, {"seeds", 3}}, "run \"s\": --seeds is not read by --method full (it is read by mrcs or lightslice)"},
        {{{"id", "c"}, {"method", "mrcs"}, {"rows", 20}, {"cut-map", dir + "/c.png"}}, "run \"c\": --cut-map is not read by --method mrcs (it is read by lightcuts)"},
        {{{"id", "p"}, {"method", "path"}, {"pixels", 300}}, "run \"p\": --pixels 300 exceeds the 16x16 = 256 pixels"},
        {{{"id", "o"}, {"method", "mrcs"}, {"rows", 20}, {"columns", "0"}}, "run \"o\": --columns: '0' is not a whole number"},
    };
    for (const auto& [bad, message] : cases) {
        const nlohmann::json study = {{"output", "refused"},
                                      {"defaults", {{"scene", test::scene_path("cornell_box")}, {"width", 16}, {"levels", 1}}},
                                      {"runs", {{{"id", "full"}, {"method", "full"}}, bad}}};
        fs::remove_all(dir + "/refused");
        const std::string path = write_study(dir, study);
        expect_error("batch " + path + " --list", 2, path + ": " + message);
        expect_error("batch " + path, 2, path + ": " + message);
        EXPECT_FALSE(fs::exists(dir + "/refused")) << message;  // nothing rendered, no results
    }
}

// A study's defaults apply to the runs whose method reads them; a run that sets a flag its method
// does not read is refused (above).
TEST(Cli, AStudysDefaultsApplyWhereTheMethodReadsThem) {
    const std::string dir = out_dir();
    nlohmann::json study = small_study("defaults");
    study["defaults"]["rows"] = 30;
    study["defaults"]["max-bounces"] = 1;
    study["runs"][1].erase("rows");
    study["runs"].push_back({{"id", "path"}, {"method", "path"}});
    const RunResult r = mrcs("batch --list " + write_study(dir, study));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("mrcs-20 "), std::string::npos) << r.out;
}

// Every flag given that the method does not read is refused, naming the flag and the method,
// before anything is read or written (pbrt-v4's ReportUnused; docs/DESIGN.md section 6).
TEST(Cli, AFlagTheMethodDoesNotReadIsRefused) {
    const std::string dir = out_dir(), render = "render " + test::scene_path("cornell_box") + " --width 8 -o " + dir + "/x.exr ";
    const std::string vpl_methods = "full, mrcs, random, lightcuts or lightslice";
    const std::pair<std::string, std::string> cases[] = {
        {"--method full --rows 5", "--rows is not read by --method full (it is read by mrcs)"},
        {"--method full --rows 300", "--rows is not read by --method full (it is read by mrcs)"},  // the default
        {"--method path --levels 3", "--levels is not read by --method path (it is read by " + vpl_methods + ")"},
        {"--method path --levels 1", "--levels is not read by --method path (it is read by " + vpl_methods + ")"},
        {"--method random --rows-out " + dir + "/r.npy", "--rows-out is not read by --method random (it is read by mrcs)"},
        {"--method mrcs --lightcuts-error 0.1", "--lightcuts-error is not read by --method mrcs (it is read by lightcuts)"},
        {"--method lightcuts --seeds 2", "--seeds is not read by --method lightcuts (it is read by mrcs or lightslice)"},
        {"--method path --overlay " + dir + "/o.png", "--overlay is not read by --method path (it is read by " +
                                                          vpl_methods + ")"},
    };
    for (const auto& [flags, message] : cases) {
        const RunResult r = mrcs(render + flags);
        EXPECT_NE(r.status, 0) << flags;
        EXPECT_EQ(r.err, "mrcs: error: " + message + "\n") << flags;
        EXPECT_FALSE(fs::exists(dir + "/x.exr")) << flags;
        EXPECT_FALSE(fs::exists(dir + "/r.npy")) << flags;
    }
    // The same from bench: --case full reads no MRCS flag.
    const RunResult bench = mrcs("bench --case full --width 8 --rows 5");
    EXPECT_NE(bench.status, 0);
    EXPECT_EQ(bench.err, "mrcs: error: --rows is not read by --method full (it is read by mrcs)\n");
}

// --help says each flag's type in words and its default, with none of CLI11's own notation, and
// bench shows only the flags its cases read.
TEST(Cli, HelpNamesTypesInWords) {
    const std::string dir = out_dir();
    for (const char* command : {"render", "matrix", "bench", "batch"}) {
        const RunResult r = mrcs(std::string(command) + " --help");
        ASSERT_EQ(r.status, 0) << command;
        for (const char* internal : {"UINT", "INT:", "ENUM", "TEXT", "FLOAT:", "->", " OR {", "=0", "=1 "})
            EXPECT_EQ(r.out.find(internal), std::string::npos) << command << ": " << internal << "\n" << r.out;
    }
    const std::string render = mrcs("render --help").out;
    for (const char* shown : {"--width INT in [1, 65536]", "--vpl-weights formfactor|seed", "--env-color R,G,B in",
                              "--hemicube N1[,N2..] in [2, 4096]", "(default: formfactor)", "(default: 1)",
                              "--rows-out FILE.npy"})
        EXPECT_NE(render.find(shown), std::string::npos) << shown;
    const std::string bench = mrcs("bench --help").out;
    EXPECT_EQ(bench.find("--method mrcs"), std::string::npos) << bench;
    EXPECT_NE(bench.find("--case mrcs:"), std::string::npos) << bench;
    EXPECT_EQ(bench.find("--lightcuts-error"), std::string::npos) << bench;
}

// The report's cache_keys: the VPL set's equal for two methods on the same VPL settings and apart
// for another seed; none for the path tracer.
TEST(Cli, TheReportNamesTheCacheKeysOfItsSets) {
    const std::string dir = out_dir(), render = "render " + test::scene_path("cornell_box") + " --width 8 --area-samples 4 ";
    ASSERT_EQ(mrcs(render + "--method full -o " + dir + "/full.exr").status, 0);
    ASSERT_EQ(mrcs(render + "--method mrcs --rows 8 --columns 8 -o " + dir + "/mrcs.exr").status, 0);
    ASSERT_EQ(mrcs(render + "--method full --seed 2 -o " + dir + "/seed.exr").status, 0);
    ASSERT_EQ(mrcs(render.substr(0, render.find(" --area")) + " --method path -o " + dir + "/path.exr").status, 0);
    auto keys = [&](const std::string& name) { return nlohmann::json::parse(bytes(dir + "/" + name + ".json"))["cache_keys"]; };
    EXPECT_TRUE(keys("full")["vpls"].is_string());
    EXPECT_EQ(keys("full"), keys("mrcs"));
    EXPECT_NE(keys("full")["vpls"], keys("seed")["vpls"]);
    EXPECT_NE(keys("full")["gather_points"], keys("seed")["gather_points"]);
    EXPECT_EQ(keys("path"), (nlohmann::json{{"vpls", nullptr}, {"gather_points", nullptr}}));
}

TEST(Cli, AnInterruptedStudyResumesWhereItStopped) {
    const std::string dir = out_dir();
    fs::remove_all(dir + "/out");
    fs::remove_all(dir + "/whole");
    nlohmann::json study = small_study("out");
    for (int k : {1, 2}) study["runs"][k]["spp"] = 9;  // slow enough to be killed during
    const std::string path = write_study(dir, study);
    // Kill -9 the study as soon as its first run has finished.
    ASSERT_EQ(std::system(("(" + std::string(MRCS_BINARY) + " batch " + path + " >/dev/null 2>&1 & echo $! >" + dir +
                           "/pid)").c_str()), 0);
    for (int i = 0; i < 3000 && !fs::exists(dir + "/out/full.json"); ++i) usleep(2000);
    ASSERT_EQ(std::system(("kill -9 $(cat " + dir + "/pid)").c_str()), 0);
    usleep(100000);
    ASSERT_TRUE(fs::exists(dir + "/out/full.json"));
    ASSERT_FALSE(fs::exists(dir + "/out/random.json")) << "the study ended before it could be interrupted";
    const std::string first_report = bytes(dir + "/out/full.json"), first_exr = bytes(dir + "/out/full.exr");
    const RunResult resumed = mrcs("batch " + path);
    ASSERT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("[1/4] full: done before, skipped"), std::string::npos) << resumed.err;
    EXPECT_EQ(bytes(dir + "/out/full.json"), first_report);  // not redone
    EXPECT_EQ(bytes(dir + "/out/full.exr"), first_exr);
    // The same results as a study never interrupted, but for the timings.
    study["output"] = "whole";
    ASSERT_EQ(mrcs("batch " + write_study(dir, study)).status, 0);
    EXPECT_EQ(csv_without_timings(dir + "/out/results.csv"), csv_without_timings(dir + "/whole/results.csv"));
    EXPECT_EQ(bytes(dir + "/out/random.exr"), bytes(dir + "/whole/random.exr"));
    // Run again, nothing is redone; --force redoes everything.
    const std::string before = bytes(dir + "/out/results.csv");
    EXPECT_NE(mrcs("batch " + path).err.find("0 to render"), std::string::npos);
    EXPECT_EQ(bytes(dir + "/out/results.csv"), before);
    EXPECT_NE(mrcs("batch " + path + " --force").err.find("4 to render"), std::string::npos);
}

// Numeric flags of every command refuse NaN, infinities, zero or negatives where meaningless and
// values out of range, by name: the message has the flag, the value and what is allowed. Each
// class of bad value is tried on several whole-number and float flags (each run starts a process).
TEST(Cli, NumericFlagsRefuseNanInfinityAndOutOfRangeByName) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    const std::map<std::string, std::string> command = {{"render", "render " + scene + " -o " + dir + "/x.exr"},
                                                        {"matrix", "matrix " + scene + " --out " + dir + "/A.npy"},
                                                        {"bench", "bench"}};
    struct BadValue {
        const char *command, *flag, *value;
    };
    const BadValue bad[] = {
        // whole numbers
        {"render", "--width", "nan"}, {"render", "--width", "0"}, {"render", "--height", "inf"},
        {"render", "--env-lights", "-1"}, {"render", "--spp", "2.5"}, {"render", "--seed", "-1"},
        {"render", "--threads", "100000"}, {"render", "--levels", "17"}, {"render", "--area-samples", "0"},
        {"render", "--hemicube", "8,inf"}, {"render", "--rows", "nan"}, {"render", "--columns", "0"},
        {"render", "--phase1", "1e30"}, {"render", "--block-samples", "-3"}, {"render", "--mrcs-seed", "inf"},
        {"render", "--seeds", "0"}, {"render", "--max-bounces", "nan"}, {"render", "--max-vpls", "0"},
        {"matrix", "--width", "inf"}, {"bench", "--rows", "-1"},
        // floats
        {"render", "--max-memory", "inf"}, {"render", "--max-memory", "-1"}, {"render", "--clamp-distance", "nan"},
        {"render", "--clamp-distance", "-inf"}, {"render", "--clamp-distance", "2"}, {"render", "--exposure", "inf"},
        {"matrix", "--max-matrix-bytes", "nan"}, {"matrix", "--max-matrix-bytes", "0"}, {"matrix", "--max-memory", "nan"},
        {"bench", "--tile-fraction", "nan"}, {"bench", "--tile-fraction", "inf"}, {"bench", "--tile-fraction", "0"},
        {"bench", "--tile-fraction", "2"},
    };
    for (const BadValue& b : bad) {
        const std::string args = command.at(b.command) + " " + b.flag + " " + b.value;
        const RunResult r = mrcs(args);
        EXPECT_NE(r.status, 0) << args;
        const std::string value = b.value, element = value.substr(value.rfind(',') + 1);  // of a list: the bad one
        EXPECT_NE(r.err.find(std::string(b.flag) + ": '" + element + "' is"), std::string::npos) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(" in ["), std::string::npos) << args << "\n" << r.err;  // what is allowed
    }
    EXPECT_FALSE(fs::exists(dir + "/x.exr"));
    EXPECT_FALSE(fs::exists(dir + "/A.npy"));
}

// The guards refuse before anything big is allocated: these runs would need petabytes of memory
// or 1e125 VPLs, so a refusal with the estimate is the only way they can have ended.
TEST(Cli, RunsTooBigForTheMachineAreRefusedWithTheEstimate) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    auto number_after = [](const std::string& text, const std::string& label) {
        const size_t at = text.find(label);
        return at == std::string::npos ? 0.0 : std::stod(text.substr(at + label.size()));
    };
    const RunResult memory = mrcs("render " + scene + " --width 65536 --height 65536 --spp 1048576 -o " + dir + "/a.exr");
    EXPECT_NE(memory.status, 0);
    EXPECT_GT(number_after(memory.err, "the run needs about "), 1e15) << memory.err;  // bytes
    EXPECT_NE(memory.err.find("lower --width, --height, --spp, --edge-spp, or set --max-memory"), std::string::npos) << memory.err;

    const RunResult vpls = mrcs("render " + scene + " --levels 16 --hemicube 4096 -o " + dir + "/b.exr");
    EXPECT_NE(vpls.status, 0);
    EXPECT_GT(number_after(vpls.err, "the VPL set could grow to "), 1e100) << vpls.err;
    EXPECT_NE(vpls.err.find("over --max-vpls 10000000"), std::string::npos) << vpls.err;

    expect_clean_failure("render " + scene + " --method mrcs --rows 20000 --width 512 --max-memory 1e9 -o " + dir + "/c.exr",
                         "more than --max-memory 1 GB; lower --rows");
    expect_clean_failure("matrix " + scene + " --max-memory 1000 --out " + dir + "/A.npy", "more than --max-memory 1 kB");
    expect_clean_failure("bench " + scene + " --max-vpls 10", "over --max-vpls 10;");
    for (const char* file : {"a.exr", "b.exr", "c.exr", "A.npy"}) EXPECT_FALSE(fs::exists(dir + "/" + file)) << file;
}

TEST(Cli, AParserMessageQuotingDataIsCutToAFewHundredCharacters) {
    test::GltfWriter w = test::lit_quad();
    w.floats(std::vector<float>(30000, 0.5f), "VEC3", 3);
    const std::string path = w.write("cli_short_buffer");
    nlohmann::json doc = nlohmann::json::parse(bytes(path));
    doc["buffers"][0]["byteLength"] = 1 << 20;  // more than the data URI holds
    std::ofstream(path) << doc.dump();
    const RunResult r = mrcs("render " + path + " -o " + out_dir() + "/x.exr");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find(path + ": buffer 0: "), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 300u + std::string("mrcs: error: \n").size()) << r.err;
}

// Whether process `pid` has its SIGTERM handler installed (the SigCgt mask of /proc/PID/status).
bool catches_sigterm(pid_t pid) {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (SIGTERM - 1)) & 1;
    return false;
}

TEST(Cli, SigtermDuringARenderLeavesNoFileAndExits143) {
    const std::string dir = out_dir() + "/outputs";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string exr = dir + "/render.exr", scene = test::scene_path("cornell_box");
    // About a minute of full render at 256 x 256: it is still running when the signal comes.
    std::vector<std::string> args = {MRCS_BINARY, "render", scene, "--width", "256", "-o", exr};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, MRCS_BINARY, &quiet, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&quiet);
    const auto start = std::chrono::steady_clock::now();
    while (!catches_sigterm(pid) && std::chrono::steady_clock::now() - start < std::chrono::seconds(30))
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the render
    kill(pid, SIGTERM);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 143);
    for (const auto& entry : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << entry.path();
}

// The bench's raw loop traces the very rays of the full render (it refuses to report otherwise), in
// chunks of VPLs small enough here that there are several: its count is the render's.
TEST(Cli, BenchTracesTheFullRendersRaysInItsRawLoop) {
    const std::string dir = out_dir();
    const std::string flags = " " + test::scene_path("cornell_box") + " --width 48 --height 48 --area-samples 64";
    const RunResult b = mrcs("bench" + flags + " --json " + dir + "/bench.json");
    ASSERT_EQ(b.status, 0) << b.err;
    ASSERT_EQ(mrcs("render" + flags + " -o " + dir + "/full.exr").status, 0);
    const nlohmann::json bench = nlohmann::json::parse(bytes(dir + "/bench.json"));
    const nlohmann::json full = nlohmann::json::parse(bytes(dir + "/full.json"));
    EXPECT_EQ(bench["shadow_rays"], full["shadow_rays"]["total"]);
    EXPECT_GT(bench["raw_embree"]["seconds"].get<double>(), 0.0);
    EXPECT_GT(bench["vpls"].get<int>(), static_cast<int>((1 << 17) / (48 * 48 / 16)));  // more than one chunk
}

}  // namespace
}  // namespace mrcs
