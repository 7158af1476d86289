// The loop a front end sees (current_progress) and stopping loops (StopScope).
#include "mrcs/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

namespace mrcs {
namespace {

// Loops on different threads (two renders from Python) end in any order; the one shown is the
// newest still running, never one that has ended.
TEST(Progress, TheCurrentLoopIsTheNewestStillRunningWhateverOrderTheyEndIn) {
    auto first = std::make_unique<Progress>("first", 10);
    auto second = std::make_unique<Progress>("second", 20);
    second->advance(3);
    ASSERT_TRUE(current_progress());
    EXPECT_EQ(current_progress()->label, "second");
    EXPECT_EQ(current_progress()->done, 3u);
    first.reset();  // the older one ends first
    EXPECT_EQ(current_progress()->label, "second");
    second.reset();
    EXPECT_FALSE(current_progress()) << "an ended loop is still shown: " << current_progress()->label;
    {
        const Progress outer("outer", 1);
        { const Progress inner("inner", 1); }
        EXPECT_EQ(current_progress()->label, "outer");
    }
    EXPECT_FALSE(current_progress());
}

// Two renders on two threads, each in its own scope: stopping one leaves the other running, and a
// loop stops wherever it is advanced (TBB's threads are in no scope).
TEST(Progress, AStopEndsTheLoopsOfItsScopeOnly) {
    StopFlag stop{false}, other{false};
    const StopScope scope(stop);
    Progress loop("loop", 4);
    loop.advance();
    std::thread theirs([&] {
        const StopScope their_scope(other);
        Progress their_loop("theirs", 3);
        stop = true;
        EXPECT_NO_THROW(their_loop.advance());
        EXPECT_NO_THROW(throw_if_stopped());
    });
    theirs.join();
    EXPECT_THROW(loop.advance(), Interrupted);
    EXPECT_THROW(throw_if_stopped(), Interrupted);
    std::thread helper([&] { EXPECT_THROW(loop.advance(), Interrupted); });
    helper.join();
}

TEST(Progress, AThreadInNoScopeIsNeverStopped) {
    Progress loop("loop", 2);
    EXPECT_NO_THROW(loop.advance());
    EXPECT_NO_THROW(throw_if_stopped());
}

// The first line comes after two seconds whether or not stderr is a terminal (README), not after
// the ten seconds between lines in a log.
TEST(Progress, TheFirstLineComesAfterTwoSeconds) {
    Progress loop("slow loop", 4);
    std::this_thread::sleep_for(std::chrono::milliseconds(2100));
    testing::internal::CaptureStderr();
    loop.advance();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("slow loop:  25.0%"), std::string::npos) << err;
}

}  // namespace
}  // namespace mrcs
