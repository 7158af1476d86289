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
    EXPECT_EQ(m.pixels_compared, 8u);
    EXPECT_EQ(m.pixels_excluded, 0u);
    // relMSE: mean over channels of (x-y)^2 / (y^2 + 0.01).
    double relmse = 0.75 / 0.01;
    for (double y : {1.0, 2.0, 3.0}) relmse += 7 * (0.01 * y * y) / (y * y + 0.01);
    EXPECT_NEAR(m.relmse, relmse / 24.0, 1e-6);
    EXPECT_EQ(compare_images(reference, reference).relative_rmse, 0.0);
    EXPECT_THROW(compare_images(Image(3, 2), reference), Error);
}

// A lit image whose visible light is identical in both: the emitter pixels would drown the error.
TEST(Compare, PixelsThatSeeAnEmitterAreLeftOutGivenTheEmissionLayer) {
    Image reference(10, 10, Color(0.1f)), test(10, 10, Color(0.11f)), emission(10, 10);
    for (int x = 0; x < 10; ++x) {
        emission.at(x, 0) = Color(100.0f);
        reference.at(x, 0) = test.at(x, 0) = Color(100.0f);
    }
    const ErrorMetrics all = compare_images(test, reference);
    const ErrorMetrics lit = compare_images(test, reference, &emission);
    EXPECT_NEAR(lit.relative_rmse, 0.1, 1e-5);  // 10% off on every pixel VPLs light
    EXPECT_LT(all.relative_rmse, 0.001);        // the same error, drowned by the emitter
    EXPECT_EQ(lit.pixels_compared, 90u);
    EXPECT_EQ(lit.pixels_excluded, 10u);
    EXPECT_NEAR(lit.mean_reference.x, 0.1, 1e-6);
    EXPECT_NEAR(lit.mean_test.x, 0.11, 1e-6);
    EXPECT_NEAR(lit.max_abs_error, 0.01, 1e-6);
    EXPECT_EQ(all.pixels_excluded, 0u);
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
