// Running the mrcs binary from a test: a folder per test, the bytes of its files, the exit status
// and the output of a run.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace mrcs::test {

struct RunResult {
    int status;
    std::string out, err;
};

// A folder of the running test's own under SUITE, so that tests run in parallel never share files.
inline std::string out_dir(const std::string& suite) {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / "mrcs_tests" / suite /
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(d);
    return d.string();
}

inline std::string bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Image bytes depend on the Embree kernels that traced them: which of the two the suite runs
// under (scripts/test.sh) a byte pin was made with, "avx2" (the best of an AVX2 CPU without AVX-512)
// or "sse4.2" (MRCS_EMBREE_CONFIG=isa=sse4.2); empty for any other, which no pin holds for.
inline std::string pinned_kernels() {
    const char* env = std::getenv("MRCS_EMBREE_CONFIG");
    const std::string config = env ? env : "";
    if (config == "isa=sse4.2") return "sse4.2";
    const bool best_is_avx2 = __builtin_cpu_supports("avx2") && !__builtin_cpu_supports("avx512f");
    if (config == "isa=avx2" || (config.empty() && best_is_avx2)) return "avx2";
    return "";
}

// Runs `mrcs ARGS`, its stdout and stderr captured in files of dir.
inline RunResult run_mrcs(const std::string& args, const std::string& dir) {
    const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
    const int status = std::system((std::string(MRCS_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, bytes(out), bytes(err)};
}

}  // namespace mrcs::test
