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

// Runs `mrcs ARGS`, its stdout and stderr captured in files of dir.
inline RunResult run_mrcs(const std::string& args, const std::string& dir) {
    const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
    const int status = std::system((std::string(MRCS_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, bytes(out), bytes(err)};
}

}  // namespace mrcs::test
