#include "mrcs/hemicube.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

TEST(Hemicube, HasThreeNSquaredTexelsWhoseFormFactorsSumToOne) {
    for (int n : {2, 4, 8, 16, 64}) {
        const auto texels = make_hemicube(n);
        EXPECT_EQ(texels.size(), static_cast<size_t>(3 * n * n));
        double sum = 0.0;
        for (const auto& t : texels) sum += t.form_factor;
        EXPECT_NEAR(sum, 1.0, 1e-6) << "n = " << n;
    }
}

TEST(Hemicube, AnalyticDeltaFormFactorsConvergeToOne) {
    // The midpoint rule on each face converges as 1/n^2: the raw sum must approach 1.
    double previous_error = 1.0;
    for (int n : {4, 8, 16, 32, 128}) {
        const double error = std::abs(raw_form_factor_sum(make_hemicube(n)) - 1.0);
        EXPECT_LT(error, previous_error) << "n = " << n;
        previous_error = error;
    }
    EXPECT_LT(previous_error, 1e-4);
}

TEST(Hemicube, FullCubeCoversTheSphere) {
    for (int n : {2, 8, 32}) {
        const auto texels = make_cube(n);
        EXPECT_EQ(texels.size(), static_cast<size_t>(6 * n * n));
        double sum = 0.0;
        for (const auto& t : texels) sum += t.form_factor;
        EXPECT_NEAR(sum, 1.0, 1e-6);
    }
    EXPECT_NEAR(raw_form_factor_sum(make_cube(128)), 1.0, 1e-4);
}

TEST(Hemicube, DirectionsCoverTheUpperHemisphereOnly) {
    for (const auto& t : make_hemicube(8)) {
        EXPECT_GT(t.centre.z, 0.0f);
        EXPECT_GT(t.form_factor, 0.0f);
    }
}

TEST(Hemicube, RejectsOddResolutions) {
    EXPECT_THROW(make_hemicube(3), Error);
    EXPECT_THROW(make_cube(0), Error);
}

}  // namespace
}  // namespace mrcs
