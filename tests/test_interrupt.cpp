// SIGINT and SIGTERM remove the temporary files in flight and exit with 128 + the signal.
#include "mrcs/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

fs::path test_dir() {
    const fs::path d = fs::temp_directory_path() / "mrcs_tests" / "interrupt" /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// In a child process: a finished output, a temporary file in flight, one written and released, then `signal`.
void interrupted_while_writing(const fs::path& dir, int signal) {
    install_interrupt_handlers();
    std::ofstream(dir / "finished.exr") << "complete";
    std::ofstream(dir / ".released.tmp1.exr") << "renamed already";
    { const InFlightFile released((dir / ".released.tmp1.exr").string()); }
    std::ofstream(dir / ".out.tmp1.exr") << "partial";
    const InFlightFile in_flight((dir / ".out.tmp1.exr").string());
    std::raise(signal);
}

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, RemovesTheFilesInFlightAndExitsWith128PlusTheSignal) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process: no TBB threads forked
    const int signal = GetParam();
    const fs::path dir = test_dir();
    EXPECT_EXIT(interrupted_while_writing(dir, signal), ::testing::ExitedWithCode(128 + signal), "mrcs: interrupted");
    EXPECT_FALSE(fs::exists(dir / ".out.tmp1.exr"));
    EXPECT_TRUE(fs::exists(dir / ".released.tmp1.exr"));  // no longer registered: not the handler's to remove
    EXPECT_TRUE(fs::exists(dir / "finished.exr"));
}

INSTANTIATE_TEST_SUITE_P(SigintAndSigterm, Interrupt, ::testing::Values(SIGINT, SIGTERM));

}  // namespace
}  // namespace mrcs
