#include "mrcs/random_lights.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

double luminance(const Color& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

TEST(RandomLights, DrawsCountVplsAndKeepsTheTotalLuminanceExactly) {
    std::vector<Vpl> vpls(50);
    for (size_t j = 0; j < vpls.size(); ++j) vpls[j].flux = Color(0.1f * (j % 7), 0.05f * j, j == 3 ? 0.0f : 1.0f);
    vpls[10].flux = Color(0.0f);  // never drawn
    double total = 0.0;
    for (const Vpl& v : vpls) total += luminance(v.flux);
    const std::vector<Vpl> drawn = sample_random_vpls(vpls, 40, 7, 1.0f);
    ASSERT_FALSE(drawn.empty());
    EXPECT_LE(drawn.size(), 40u);
    // Each distinct VPL drawn t times carries t/c of the total luminance: the sum is the total.
    double sum = 0.0;
    for (const Vpl& v : drawn) {
        sum += luminance(v.flux);
        EXPECT_GT(luminance(v.flux), 0.0);
    }
    EXPECT_NEAR(sum, total, 1e-5 * total);
    EXPECT_EQ(sample_random_vpls(vpls, 40, 7, 1.0f).size(), drawn.size());  // deterministic
    EXPECT_THROW(sample_random_vpls(vpls, 0, 7, 1.0f), Error);
}

}  // namespace
}  // namespace mrcs
