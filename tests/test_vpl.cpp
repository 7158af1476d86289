#include "mrcs/vpl.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

dvec3 total_flux(const VplSet& set, int level) {
    dvec3 sum(0.0);
    for (const Vpl& v : set.vpls)
        if (v.level == level) sum += dvec3(v.flux);
    return sum;
}

TEST(Vpl, AreaLightSamplesCarryItsWholeFlux) {
    const Scene scene = test::closed_box(0.5f, Color(3.0f, 2.0f, 1.0f));
    const RayTracer tracer(scene);
    VplOptions o;
    o.levels = 0;
    o.area_samples = 37;
    const VplSet set = generate_vpls(tracer, o);
    ASSERT_EQ(set.vpls.size(), 37u);
    const double area = 0.4 * 0.4;
    const dvec3 flux = total_flux(set, 0);
    EXPECT_NEAR(flux.x, 3.0 * kPi * area, 1e-5);
    EXPECT_NEAR(flux.z, 1.0 * kPi * area, 1e-5);
    for (const Vpl& v : set.vpls) {
        EXPECT_NEAR(v.position.y, 0.9f, 1e-6f);
        EXPECT_NEAR(v.normal.y, -1.0f, 1e-6f);  // the light's front face looks down
    }
}

// In a closed box every hemicube ray lands on a surface of albedo rho, so the form-factor
// weights hand on exactly rho of the flux at each bounce, whatever the resolution or sampling.
TEST(Vpl, ClosedBoxPassesOnRhoOfTheFluxPerLevel) {
    const float rho = 0.6f;
    const Scene scene = test::closed_box(rho, Color(5.0f));
    const RayTracer tracer(scene);
    for (VplSampling sampling : {VplSampling::Hemicube, VplSampling::Random})
        for (bool jitter : {false, true}) {
            VplOptions o;
            o.levels = 2;
            o.area_samples = 16;
            o.hemicube = {8, 2};
            o.jitter = jitter;
            o.sampling = sampling;
            const VplSet set = generate_vpls(tracer, o);
            const dvec3 f0 = total_flux(set, 0), f1 = total_flux(set, 1), f2 = total_flux(set, 2);
            EXPECT_NEAR(f1.x / f0.x, rho, 1e-5) << "jitter " << jitter;
            EXPECT_NEAR(f2.x / f1.x, rho, 1e-5) << "jitter " << jitter;
            EXPECT_EQ(set.per_level[1], 16u * 3 * 8 * 8);
            EXPECT_EQ(set.per_level[2], set.per_level[1] * 3 * 2 * 2);
        }
}

TEST(Vpl, PointLightShootsAFullCube) {
    Scene scene = test::closed_box(0.5f, Color(0.0f));
    PunctualLight light;
    light.position = vec3(0.1f, -0.2f, 0.3f);
    light.intensity = Color(2.0f);
    scene.punctual_lights.push_back(light);
    scene.finalize();
    const RayTracer tracer(scene);
    VplOptions o;
    o.levels = 1;
    o.hemicube = {6};
    const VplSet set = generate_vpls(tracer, o);
    ASSERT_EQ(set.per_level[0], 1u);
    EXPECT_EQ(set.per_level[1], 6u * 6 * 6);
    EXPECT_NEAR(total_flux(set, 1).x, 0.5 * 4.0 * kPi * 2.0, 1e-4);
}

TEST(Vpl, SameSeedSameVplsOtherSeedOthers) {
    const Scene scene = test::closed_box(0.5f, Color(5.0f));
    const RayTracer tracer(scene);
    VplOptions o;
    o.levels = 1;
    o.area_samples = 8;
    o.jitter = true;
    const VplSet a = generate_vpls(tracer, o), b = generate_vpls(tracer, o);
    o.seed = 2;
    const VplSet c = generate_vpls(tracer, o);
    ASSERT_EQ(a.vpls.size(), b.vpls.size());
    bool differs = false;
    for (size_t i = 0; i < a.vpls.size(); ++i) {
        EXPECT_EQ(a.vpls[i].position, b.vpls[i].position);
        EXPECT_EQ(a.vpls[i].flux, b.vpls[i].flux);
        differs |= a.vpls[i].position != c.vpls[i].position;
    }
    EXPECT_TRUE(differs);
}

TEST(Vpl, SeedWeightingFollowsTheReportsFormula) {
    // One point light above a plane, one 2x2-per-face cube: the report's weights are
    // (1/S)(1/sqrt(1+d^2)) cos_i / r^2 with S summed over the texels.
    Scene scene = test::plane(0.5f);
    PunctualLight light;
    light.position = vec3(0.0f, 1.0f, 0.0f);
    light.intensity = Color(1.0f);
    scene.punctual_lights.push_back(light);
    scene.finalize();
    const RayTracer tracer(scene);
    VplOptions o;
    o.levels = 1;
    o.hemicube = {2};
    o.weights = VplWeights::Seed;
    const VplSet set = generate_vpls(tracer, o);
    // Texel centres at (+-0.5, +-0.5) on each face: d^2 = 0.5 everywhere, so 1/S . 1/sqrt(1.5) = 1/24.
    for (const Vpl& v : set.vpls)
        if (v.level == 1) {
            const vec3 l = v.position - light.position;
            const float r = glm::length(l);
            const float expected = 4.0f * kPi * 0.5f * (1.0f / 24.0f) * (1.0f / r) / (r * r);  // cos_i = 1/r
            EXPECT_NEAR(v.flux.x, expected, 1e-5f * expected);
        }
    EXPECT_GT(set.per_level[1], 0u);
}

}  // namespace
}  // namespace mrcs
