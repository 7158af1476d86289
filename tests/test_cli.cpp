// The mrcs command line end to end: outputs, determinism across thread counts, errors.
#include "mrcs/image_io.h"

#include "gltf_writer.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

struct RunResult {
    int status;
    std::string out, err;
};

// A folder of the running test's own, so that tests run in parallel never share files.
std::string out_dir() {
    const fs::path d = fs::temp_directory_path() / "mrcs_tests" / "cli" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(d);
    return d.string();
}

std::string bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Runs `mrcs ARGS`, capturing its output.
RunResult mrcs(const std::string& args) {
    const std::string out = out_dir() + "/stdout.txt", err = out_dir() + "/stderr.txt";
    const int status = std::system((std::string(MRCS_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, bytes(out), bytes(err)};
}


void expect_clean_failure(const std::string& args, const std::string& fragment) {
    const RunResult r = mrcs(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

const std::string kSmall = " --width 40 --height 32 --area-samples 16 --hemicube 4 --levels 2 --jitter";

TEST(Cli, OneAndTwoThreadsGiveByteIdenticalExrs) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    for (const char* method : {"full", "path", "mrcs"}) {
        const std::string args = "render " + scene + kSmall + " --spp 2 --rows 30 --columns 60 --method " + method;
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
        for (const char* key : {"load", "bvh", "vpls", "rows", "clustering", "columns", "total"})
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
    EXPECT_TRUE(fs::is_regular_file(dir + "/err.png"));
    // Against a different render the error is positive.
    ASSERT_EQ(mrcs("render " + test::scene_path("cornell_box") + kSmall + " --seed 2 -o " + dir + "/other.exr").status, 0);
    const nlohmann::json k = nlohmann::json::parse(mrcs("compare " + dir + "/other.exr " + exr + " --json").out);
    EXPECT_GT(k["relative_rmse"].get<double>(), 0.0);
}

TEST(Cli, BadInputFailsWithOneClearLine) {
    const std::string dir = out_dir();
    expect_clean_failure("render /nonexistent.gltf -o " + dir + "/x.exr", "/nonexistent.gltf: cannot open file");
    test::GltfWriter no_camera;
    no_camera.mesh(test::kQuad, no_camera.indices(test::kQuadIndices), no_camera.material({0.5f, 0.5f, 0.5f}, {1, 1, 1}));
    const std::string path = no_camera.write("no_camera");
    expect_clean_failure("render " + path + " -o " + dir + "/x.exr", "no camera");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --camera 3 -o " + dir + "/x.exr", "--camera 3 out of range");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --hemicube 5 -o " + dir + "/x.exr", "odd");
    expect_clean_failure("render " + test::scene_path("cornell_box") + " --width 8 -o /nonexistent/dir/x.exr", "does not exist");
    expect_clean_failure("compare " + dir + "/missing.exr " + dir + "/missing.exr", "missing.exr: cannot open file");
}

TEST(Cli, AFailedRunLeavesNoPartialFile) {
    const std::string dir = out_dir();
    fs::remove(dir + "/never.exr");
    EXPECT_NE(mrcs("render " + test::scene_path("cornell_box") + " --hemicube 5 -o " + dir + "/never.exr").status, 0);
    EXPECT_FALSE(fs::exists(dir + "/never.exr"));
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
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
        {"render", "--camera", "-1"}, {"render", "--spp", "2.5"}, {"render", "--seed", "-1"},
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
    EXPECT_NE(memory.err.find("lower --width, --height, --spp, or set --max-memory"), std::string::npos) << memory.err;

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

}  // namespace
}  // namespace mrcs
