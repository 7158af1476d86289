#include "mrcs/random_lights.h"

#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/threading.h"

#include "test_scenes.h"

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

// E[random] = A.1: the mean of K images from K seeds converges to the full render like 1/sqrt(K).
TEST(RandomLights, IsUnbiasedOverSeeds) {
    ThreadScope threads(0);
    const Scene scene = load_gltf(test::scene_path("cornell_box"));
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 24, 24);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    VplOptions o;
    o.area_samples = 16;
    o.hemicube = {4};
    const VplSet vpls = generate_vpls(tracer, o);
    const ShadingOptions shading{0.05f * scene.bounds().diagonal()};
    const Image full = to_image(24, 24, render_full(tracer, g, vpls.vpls, shading, false).radiance);
    std::vector<dvec3> sum(full.pixels.size(), dvec3(0.0));
    auto mean_error = [&](int k) {
        std::vector<dvec3> mean(sum.size());
        for (size_t p = 0; p < sum.size(); ++p) mean[p] = sum[p] / static_cast<double>(k);
        return compare_images(to_image(24, 24, mean), full).relative_rmse;
    };
    double single = 0.0, after16 = 0.0;
    for (int k = 1; k <= 64; ++k) {
        const std::vector<Vpl> drawn = sample_random_vpls(vpls.vpls, 24, 500 + k, scene_radius(scene));
        const std::vector<dvec3> r = render_full(tracer, g, drawn, shading, false).radiance;
        for (size_t p = 0; p < sum.size(); ++p) sum[p] += r[p];
        if (k == 1) single = mean_error(1);
        if (k == 16) after16 = mean_error(16);
    }
    const double after64 = mean_error(64);
    EXPECT_GT(single, 0.1);
    EXPECT_LT(after64, 0.2 * single);
    EXPECT_GT(after64 / after16, 0.3);
    EXPECT_LT(after64 / after16, 0.75);
}

}  // namespace
}  // namespace mrcs
