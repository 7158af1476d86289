// The loop a front end sees (current_progress) and stopping loops (request_stop).
#include "mrcs/progress.h"

#include <gtest/gtest.h>

#include <memory>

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

TEST(Progress, AStopRequestEndsEveryLoopAtItsNextStepUntilCleared) {
    Progress loop("loop", 3);
    loop.advance();
    request_stop();
    EXPECT_THROW(loop.advance(), Interrupted);
    EXPECT_THROW(throw_if_stopped(), Interrupted);
    clear_stop();
    EXPECT_NO_THROW(loop.advance());
}

}  // namespace
}  // namespace mrcs
