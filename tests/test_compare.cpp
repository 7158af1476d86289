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

// A selection of every pixel is no selection; a selection of a block is that block compared alone,
// its emitter pixels still left out.
TEST(Compare, OnlyTheSelectedPixelsAreCompared) {
    Image reference(6, 4), test(6, 4), emission(6, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            reference.at(x, y) = Color(0.1f * (1 + x), 0.2f, 0.05f * (1 + y));
            test.at(x, y) = reference.at(x, y) * (1.0f + 0.01f * (x + 2 * y)) + Color(0.0f, 0.003f * x, 0.0f);
        }
    emission.at(1, 1) = emission.at(5, 3) = Color(1.0f);
    const ErrorMetrics unselected = compare_images(test, reference, &emission);
    const Image everything(6, 4, Color(0.0f, 0.0f, 2.0f));  // any non-zero channel selects
    const ErrorMetrics all = compare_images(test, reference, &emission, &everything);
    EXPECT_EQ(all.relative_rmse, unselected.relative_rmse);
    EXPECT_EQ(all.relmse, unselected.relmse);
    EXPECT_EQ(all.pixels_compared, 22u);
    EXPECT_EQ(all.pixels_excluded, 2u);

    // The block x in [0, 3), y in [0, 2), which holds the emitter pixel (1, 1).
    Image block_mask(6, 4), block_test(3, 2), block_reference(3, 2), block_emission(3, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            block_mask.at(x, y) = Color(0.0f, 1.0f, 0.0f);
            block_test.at(x, y) = test.at(x, y);
            block_reference.at(x, y) = reference.at(x, y);
            block_emission.at(x, y) = emission.at(x, y);
        }
    const ErrorMetrics block = compare_images(test, reference, &emission, &block_mask);
    const ErrorMetrics cropped = compare_images(block_test, block_reference, &block_emission);
    EXPECT_DOUBLE_EQ(block.relative_rmse, cropped.relative_rmse);
    EXPECT_DOUBLE_EQ(block.relmse, cropped.relmse);
    EXPECT_DOUBLE_EQ(block.mean_relative_error, cropped.mean_relative_error);
    EXPECT_EQ(block.max_abs_error, cropped.max_abs_error);
    EXPECT_EQ(block.pixels_compared, 5u);
    EXPECT_EQ(block.pixels_excluded, 1u);
    EXPECT_GT(block.relative_rmse, 0.0);
    EXPECT_THROW(compare_images(test, reference, nullptr, &block_test), Error);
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
