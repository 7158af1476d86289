#include "mrcs/compare.h"
#include "mrcs/false_colour.h"
#include "mrcs/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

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
    const ErrorMetrics lit = compare_images(test, reference, {&emission});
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
    const ErrorMetrics unselected = compare_images(test, reference, {&emission});
    const Image everything(6, 4, Color(0.0f, 0.0f, 2.0f));  // any non-zero channel selects
    const ErrorMetrics all = compare_images(test, reference, {&emission, &everything});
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
    const ErrorMetrics block = compare_images(test, reference, {&emission, &block_mask});
    const ErrorMetrics cropped = compare_images(block_test, block_reference, {&block_emission});
    EXPECT_DOUBLE_EQ(block.relative_rmse, cropped.relative_rmse);
    EXPECT_DOUBLE_EQ(block.relmse, cropped.relmse);
    EXPECT_DOUBLE_EQ(block.mean_relative_error, cropped.mean_relative_error);
    EXPECT_EQ(block.max_abs_error, cropped.max_abs_error);
    EXPECT_EQ(block.pixels_compared, 5u);
    EXPECT_EQ(block.pixels_excluded, 1u);
    EXPECT_GT(block.relative_rmse, 0.0);
    EXPECT_THROW(compare_images(test, reference, {nullptr, &block_test}), Error);
}

TEST(Compare, ErrorMapScalesTheNinetyNinthPercentileToTheTopAndShowsItsScale) {
    Image reference(30, 10, Color(1.0f)), test = reference;
    for (int i = 0; i < 30; ++i) test.at(i, 0) = Color(1.5f);  // 10% of the pixels off by 0.5 per channel
    const Image error = abs_error_image(test, reference);
    const double top = percentile_99(error);
    EXPECT_NEAR(top, 1.5, 1e-6);  // summed over RGB
    const std::string path = testing::TempDir() + "/error_map.png";
    write_false_colour_map(path, error, top);
    const Image map = read_image(path);  // 8-bit, read back as 0..1
    ASSERT_EQ(map.width, 30);
    ASSERT_EQ(map.height, 10 + kScaleBarRows + kScaleLabelRows);
    auto byte = [&](int x, int y) { return std::lround(255.0f * map.at(x, y).r); };
    EXPECT_EQ(byte(0, 0), 252);  // the top of the map
    EXPECT_EQ(byte(0, 5), 0);    // no error: black
    // The bar: from the colour of 0 at its left to that of the top at its right.
    EXPECT_EQ(byte(0, 12), 0);
    EXPECT_EQ(byte(29, 12), 252);
    // Under it, white labels: "0" at the left, "1.5" at the right (its last digit ends at the edge).
    int white_left = 0, white_right = 0;
    for (int y = 10 + kScaleBarRows; y < map.height; ++y)
        for (int x = 0; x < 30; ++x)
            if (map.at(x, y) == Color(1.0f)) (x < 4 ? white_left : white_right) += x < 4 || x >= 30 - 12;
    EXPECT_EQ(white_left, 12);  // the glyph 0: 5 rows, 3 columns, hollow in the middle 3
    EXPECT_GT(white_right, 10);
    std::filesystem::remove(path);
}

// DESIGN section 5: a NaN or infinity in either image is an Error naming that image and counting
// its pixels; allowed, those pixels are counted and left out, and the rest measured as if they
// were not there.
TEST(Compare, NonFiniteDataIsRefusedNamingTheImageUnlessAllowed) {
    Image reference(4, 3, Color(0.5f)), test(4, 3, Color(0.55f));
    test.at(3, 2) = Color(0.6f);
    for (const bool in_reference : {true, false}) {
        Image x = test, y = reference;
        Image& bad = in_reference ? y : x;
        bad.at(1, 0).g = NAN;
        bad.at(2, 1).b = INFINITY;
        try {
            compare_images(x, y);
            FAIL() << "non-finite data compared";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), std::string("the ") + (in_reference ? "reference" : "test") +
                                                 " image has 2 of 12 pixels NaN or infinite (--allow-nonfinite "
                                                 "counts them and leaves them out)");
        }
        CompareOptions allowed;
        allowed.allow_nonfinite = true;
        const ErrorMetrics m = compare_images(x, y, allowed);
        EXPECT_EQ(m.pixels_nonfinite, 2u);
        EXPECT_EQ(m.pixels_compared, 10u);
        EXPECT_EQ(m.pixels_excluded, 0u);
        // The same as the finite pixels alone: those two made equal in both.
        Image xf = x, yf = y;
        for (Image* im : {&xf, &yf}) im->at(1, 0) = im->at(2, 1) = Color(0.0f);
        const ErrorMetrics finite = compare_images(xf, yf);
        EXPECT_DOUBLE_EQ(m.relative_rmse, finite.relative_rmse);
        EXPECT_DOUBLE_EQ(m.max_abs_error, finite.max_abs_error);
        EXPECT_TRUE(std::isfinite(m.relative_rmse) && std::isfinite(m.relmse) && std::isfinite(m.mean_relative_error));
    }
}

TEST(Compare, NoPixelLeftToCompareIsAnError) {
    const Image reference(3, 2, Color(1.0f)), test(3, 2, Color(2.0f)), emission(3, 2, Color(5.0f));
    try {
        compare_images(test, reference, {&emission});
        FAIL() << "zero pixels compared gave metrics";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "no pixel to compare: of the 6 selected, 6 see an emitter and 0 are NaN or infinite");
    }
    const Image none(3, 2);  // a selection of no pixel
    EXPECT_THROW(compare_images(test, reference, {nullptr, &none}), Error);
    Image nan = reference;
    for (Color& c : nan.pixels) c.r = NAN;
    CompareOptions allowed;
    allowed.allow_nonfinite = true;
    EXPECT_THROW(compare_images(test, nan, allowed), Error);
}

// The path tracer at several samples a pixel sees part of the light in pixels around it where a
// 1-spp full render sees none (its emission layer is black there): values near the light's
// radiance against the reference's few tenths, which alone would make the error 200%. Left out
// where either image sees an emitter, the error is that of the light VPLs carry.
// The study report's error map is the relative error mean_relative_error averages, pixel by pixel:
// NaN where a pixel is not compared (an emitter in either image, outside the selection) or its
// reference is near-black, and the mean of the rest is mean_relative_error.
TEST(Compare, TheRelativeErrorMapIsThePerPixelErrorTheMeanRelativeErrorAverages) {
    Image reference(5, 4), test(5, 4), emission(5, 4), test_emission(5, 4), selection(5, 4, Color(1.0f));
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            reference.at(x, y) = Color(0.1f * (1 + x), 0.2f + 0.1f * y, 0.3f);
            test.at(x, y) = reference.at(x, y) * Color(1.0f + 0.02f * x, 1.0f - 0.01f * y, 1.0f + 0.03f * (x + y));
        }
    emission.at(1, 1) = Color(5.0f);
    test_emission.at(2, 3) = Color(1.0f);
    selection.at(4, 0) = Color(0.0f);
    reference.at(3, 2) = Color(1e-6f);  // near-black
    const CompareOptions options{&emission, &selection, false, &test_emission, false};
    const std::vector<float> map = relative_error_map(test, reference, options);
    ASSERT_EQ(map.size(), 20u);
    double sum = 0.0;
    size_t count = 0;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            const float v = map[static_cast<size_t>(y) * 5 + x];
            const bool out = (x == 1 && y == 1) || (x == 2 && y == 3) || (x == 4 && y == 0) || (x == 3 && y == 2);
            EXPECT_EQ(std::isnan(v), out) << x << ", " << y;
            if (out) continue;
            const Color d = glm::abs(test.at(x, y) - reference.at(x, y)), r = reference.at(x, y);
            EXPECT_NEAR(v, (d.r + d.g + d.b) / (r.r + r.g + r.b), 1e-6);
            sum += v;
            ++count;
        }
    EXPECT_NEAR(sum / count, compare_images(test, reference, options).mean_relative_error, 1e-7);
    EXPECT_THROW(relative_error_map(Image(3, 2), reference), Error);
}

TEST(Compare, APixelIsLeftOutWhereEitherImageSeesAnEmitter) {
    Image reference(8, 8, Color(0.2f)), test(8, 8, Color(0.21f)), reference_emission(8, 8), test_emission(8, 8);
    for (int x = 2; x < 6; ++x) {
        reference_emission.at(x, 0) = Color(40.0f);  // the light, seen at the pixel centres
        reference.at(x, 0) = test.at(x, 0) = Color(40.0f);
    }
    for (int x = 1; x < 7; ++x) {  // anti-aliased: part of the light in the pixels beside it
        if (x == 1 || x == 6) test.at(x, 0) = Color(20.0f);
        test_emission.at(x, 0) += Color(x == 1 || x == 6 ? 19.8f : 40.0f);
        test.at(x, 1) = Color(10.0f);
        test_emission.at(x, 1) = Color(9.8f);
    }
    const ErrorMetrics reference_only = compare_images(test, reference, {&reference_emission});
    EXPECT_GT(reference_only.relative_rmse, 2.0);
    CompareOptions both;
    both.reference_emission = &reference_emission;
    both.test_emission = &test_emission;
    const ErrorMetrics m = compare_images(test, reference, both);
    EXPECT_EQ(m.pixels_excluded, 4u + 2u + 6u);
    EXPECT_EQ(m.pixels_compared, 64u - 12u);
    EXPECT_NEAR(m.relative_rmse, 0.05, 1e-5);  // 5% off on every pixel VPLs light
    EXPECT_NEAR(m.max_abs_error, 0.01, 1e-6);
    // Reference::measure does the same given the test's emission, and leaves none out with
    // --include-emitters.
    Reference r{reference, reference_emission, std::nullopt, MeasureOptions{}};
    EXPECT_EQ(r.measure(test, &test_emission).relative_rmse, m.relative_rmse);
    r.options.include_emitters = true;
    EXPECT_EQ(r.measure(test, &test_emission).pixels_excluded, 0u);
}

}  // namespace
}  // namespace mrcs
