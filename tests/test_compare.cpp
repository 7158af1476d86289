#include "mrcs/compare.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

TEST(Compare, MetricsOfAKnownDifference) {
    Image reference(4, 2, Color(1.0f, 2.0f, 3.0f)), test(4, 2, Color(1.1f, 2.2f, 3.3f));
    reference.at(0, 0) = Color(0.0f);  // black in the reference: left out of the relative error
    test.at(0, 0) = Color(0.5f);
    const ErrorMetrics m = compare_images(test, reference);
    // sum (x-y)^2 = 7 * 0.14 + 0.75, sum y^2 = 7 * 14.
    EXPECT_NEAR(m.relative_rmse, std::sqrt((7 * 0.14 + 0.75) / (7 * 14.0)), 1e-6);
    EXPECT_NEAR(m.mean_relative_error, 0.1, 1e-6);
    EXPECT_NEAR(m.max_abs_error, 0.5, 1e-6);
    EXPECT_EQ(m.pixels, 8u);
    EXPECT_EQ(compare_images(reference, reference).relative_rmse, 0.0);
    EXPECT_THROW(compare_images(Image(3, 2), reference), Error);
}

TEST(Compare, ErrorMapScalesTheNinetyNinthPercentileToTheTop) {
    Image reference(10, 10, Color(1.0f)), test = reference;
    for (int i = 0; i < 10; ++i) test.at(i, 0) = Color(1.5f);  // 10% of the pixels off by 0.5 per channel
    double top = 0.0;
    const std::vector<uint8_t> rgb = false_colour(abs_error_image(test, reference), &top);
    EXPECT_NEAR(top, 1.5, 1e-6);  // summed over RGB
    EXPECT_EQ(rgb.size(), 300u);
    EXPECT_EQ(rgb[0], 252);  // the top of the map
    EXPECT_EQ(rgb[3 * 10], 0);  // no error: black
}

}  // namespace
}  // namespace mrcs
