// The one log sink: what the library says reaches the sink that is set, whole, from any thread.
#include "mrcs/log.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace mrcs {
namespace {

TEST(Log, EveryMessageReachesTheSinkThatIsSetWholeAndWithItsLevelFromAnyThread) {
    std::mutex mutex;
    std::vector<std::pair<LogLevel, std::string>> heard;
    set_log_sink([&](LogLevel level, const std::string& message) {
        const std::lock_guard<std::mutex> lock(mutex);
        heard.emplace_back(level, message);
    });
    EXPECT_FALSE(log_to_terminal()) << "a sink of one's own is no terminal";
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([t] {
            for (int k = 0; k < 100; ++k) log_info(formatted("thread %d message %d", t, k));
        });
    for (std::thread& t : threads) t.join();
    log_warning("odd");
    log(LogLevel::Progress, "loop: 50%");
    set_log_sink(nullptr);
    log_info("to stderr, not to the sink");

    ASSERT_EQ(heard.size(), 402u);
    for (int t = 0; t < 4; ++t)
        for (int k = 0; k < 100; ++k)
            EXPECT_NE(std::find(heard.begin(), heard.end(), std::pair(LogLevel::Info, formatted("thread %d message %d", t, k))),
                      heard.end());
    EXPECT_EQ(heard[400], std::pair(LogLevel::Warning, std::string("odd")));
    EXPECT_EQ(heard[401], std::pair(LogLevel::Progress, std::string("loop: 50%")));
}

TEST(Log, FormattedIsPrintfIntoAStringOfAnyLength) {
    EXPECT_EQ(formatted("%d runs, %.2f s, %s", 3, 1.5, "done"), "3 runs, 1.50 s, done");
    EXPECT_EQ(formatted("%s", std::string(5000, 'x').c_str()).size(), 5000u);
    EXPECT_EQ(formatted("%s", ""), "");
}

}  // namespace
}  // namespace mrcs
