#include "mrcs/error_text.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

TEST(ErrorText, ADataUriIsReplacedByItsLength) {
    const std::string payload(100000, 'A');
    const std::string m = bounded_message("Failed to decode 'uri' : data:application/octet-stream;base64," + payload +
                                          "== in Buffer\n");
    EXPECT_EQ(m, "Failed to decode 'uri' : data:application/octet-stream;base64,[100002 characters] in Buffer");
}

TEST(ErrorText, BoundingTwiceChangesNothingAndShortPayloadsStay) {
    const std::string once = bounded_message("at data:;base64," + std::string(5000, 'x') + " and data:text/plain,hi");
    EXPECT_EQ(once, "at data:;base64,[5000 characters] and data:text/plain,hi");
    EXPECT_EQ(bounded_message(once), once);  // main bounds the library's messages again
}

TEST(ErrorText, MessagesAreOneLineAndCutToTheLimit) {
    EXPECT_EQ(bounded_message("a\nb\r\n\tc  \n"), "a b c");
    const std::string long_text(1000, 'x');
    const std::string m = bounded_message(long_text, 50);
    EXPECT_EQ(m.size(), 50u);
    EXPECT_EQ(m.substr(47), "...");
    EXPECT_EQ(bounded_message("short", 50), "short");
}

TEST(ErrorText, TheCutNeverSplitsAUtf8Character) {
    std::string text;
    for (int i = 0; i < 100; ++i) text += "\xc3\xa9";  // é, two bytes each
    const std::string m = bounded_message(text, 20);
    ASSERT_LE(m.size(), 20u);
    EXPECT_EQ((m.size() - 3) % 2, 0u) << m;  // whole characters before the "..."
}

// "did you mean": the name fewest edits away, if it is close enough to be a slip.
TEST(ErrorText, TheNearestNameIsTheOneFewestEditsAway) {
    const std::vector<std::string> flags = {"--width", "--height", "--seed", "--spp", "--seeds"};
    EXPECT_EQ(nearest_name("--widht", flags), "--width");  // two letters swapped: two edits
    EXPECT_EQ(nearest_name("--heigth", flags), "--height");
    EXPECT_EQ(nearest_name("--seds", flags), "--seeds");  // one edit; --seed is two
    EXPECT_EQ(nearest_name("--sed", flags), "--seed");
    EXPECT_EQ(nearest_name("--xyzzy-plugh", flags), "");  // nothing close
    EXPECT_EQ(did_you_mean("rendr", {"render", "compare", "batch"}), " (did you mean render?)");
    EXPECT_EQ(did_you_mean("frobnicate", {"render", "compare", "batch"}), "");
}

}  // namespace
}  // namespace mrcs
