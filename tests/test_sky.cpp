// Suns and the sky (docs/DESIGN.md section 8): the lat-long convention, the sky suns' estimate, the
// directional column and ortho grid, and agreement with the path tracer.
#include "mrcs/environment.h"

#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/mrcs.h"
#include "mrcs/overlay.h"
#include "mrcs/path_tracer.h"
#include "mrcs/random_lights.h"
#include "mrcs/threading.h"

#include "test_scenes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

namespace mrcs {
namespace {

void expect_uv(const vec3& d, float u, float v) {
    const vec2 uv = latlong_uv(glm::normalize(d));
    EXPECT_NEAR(uv.x, u, 1e-6f) << d.x << "," << d.y << "," << d.z;
    EXPECT_NEAR(uv.y, v, 1e-6f) << d.x << "," << d.y << "," << d.z;
}

TEST(Environment, LatLongMappingFollowsTheFormula) {
    expect_uv({0, 0, -1}, 0.0f, 0.5f);   // u = 0 looks along -Z
    expect_uv({1, 0, 0}, 0.25f, 0.5f);
    expect_uv({0, 0, 1}, 0.5f, 0.5f);
    expect_uv({-1, 0, 0}, 0.75f, 0.5f);  // atan2 < 0 wraps to [0, 1)
    EXPECT_EQ(latlong_uv({0, 1, 0}).y, 0.0f);  // straight up is row 0 (u is arbitrary at the poles)
    EXPECT_EQ(latlong_uv({0, -1, 0}).y, 1.0f);
    const vec3 d = glm::normalize(vec3(0.3f, 0.5f, 0.8f));
    expect_uv(d, std::atan2(d.x, -d.z) / (2.0f * kPi), std::acos(d.y) / kPi);
    for (const vec3& w : {vec3(0.2f, -0.7f, -0.3f), vec3(-0.9f, 0.1f, 0.4f), vec3(0.0f, 0.3f, 1.0f)}) {
        const vec2 uv = latlong_uv(glm::normalize(w));
        const vec3 back = latlong_direction(uv.x, uv.y);
        EXPECT_NEAR(glm::length(back - glm::normalize(w)), 0.0f, 1e-6f);
    }
}

// A 4 x 2 map of distinct texels: a direction at a pixel centre reads that texel, halfway between
// two centres their mean; u wraps, v clamps.
TEST(Environment, LookupIsBilinearBetweenPixelCentres) {
    Image map(4, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) map.at(x, y) = Color(static_cast<float>(x + 4 * y), 1.0f, 0.0f);
    const Environment sky = Environment::from_map(map, 2.0f);
    auto at = [&](float u, float v) { return sky.radiance(latlong_direction(u, v)).r; };
    EXPECT_NEAR(at(1.5f / 4, 0.5f / 2), 2.0f * 1, 1e-5f);       // the centre of texel (1, 0)
    EXPECT_NEAR(at(2.5f / 4, 1.5f / 2), 2.0f * 6, 1e-5f);       // texel (2, 1)
    EXPECT_NEAR(at(2.0f / 4, 0.5f / 2), 2.0f * 1.5f, 1e-5f);    // between (1, 0) and (2, 0)
    EXPECT_NEAR(at(0.0f, 0.5f / 2), 2.0f * 1.5f, 1e-5f);        // wraps: between (3, 0) and (0, 0)
    EXPECT_NEAR(at(0.5f / 4, 0.5f), 2.0f * 2.0f, 1e-5f);        // between rows: (0 + 4) / 2
    EXPECT_NEAR(at(0.5f / 4, 0.02f), 2.0f * 0.0f, 1e-5f);       // above row 0's centre: clamped
    EXPECT_NEAR(sky.radiance(vec3(0, 1, 0)).g, 2.0f, 1e-6f);
}

// The sampling pdf integrates to one and matches the sampled directions' density.
TEST(Environment, SamplingPdfIsADensityOverTheSphere) {
    Image map(8, 4, Color(0.1f));
    map.at(3, 1) = Color(50.0f);
    const Environment sky = Environment::from_map(map, 1.0f);
    double integral = 0.0;
    const int nu = 400, nv = 200;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const float u = (i + 0.5f) / nu, v = (j + 0.5f) / nv;
            integral += sky.pdf(latlong_direction(u, v)) * std::sin(kPi * v) * (2 * kPi / nu) * (kPi / nv);
        }
    EXPECT_NEAR(integral, 1.0, 2e-3);
    for (int k = 0; k < 50; ++k) {
        const Environment::Sample s = sky.sample((k + 0.5) / 50, (k % 7 + 0.5f) / 7);
        EXPECT_NEAR(glm::length(s.direction), 1.0f, 1e-5f);
        EXPECT_NEAR(s.pdf, sky.pdf(s.direction), 1e-4f * s.pdf);
    }
    // A constant sky is sampled uniformly over the sphere.
    EXPECT_NEAR(Environment::constant(Color(2.0f)).pdf(glm::normalize(vec3(0.3f, -0.2f, 0.5f))), 0.25f * kInvPi, 1e-6f);
}

// Irradiance on a plane of normal n from the suns, against the integral of L cos over the sphere.
double sun_irradiance(const std::vector<DirectionalLight>& suns, const vec3& n) {
    double e = 0.0;
    for (const DirectionalLight& s : suns) e += s.irradiance.r * std::max(0.0f, -glm::dot(n, s.direction));
    return e;
}

double sky_irradiance(const Environment& sky, const vec3& n) {
    double e = 0.0;
    const int nu = 1000, nv = 500;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const float u = (i + 0.5f) / nu, v = (j + 0.5f) / nv;
            const vec3 d = latlong_direction(u, v);
            e += sky.radiance(d).r * std::max(0.0f, glm::dot(n, d)) * std::sin(kPi * v) * (2 * kPi / nu) * (kPi / nv);
        }
    return e;
}

// E[sum of the sky suns' direct light] = the sky's direct light: the mean over seeds converges to
// the integral, like 1/sqrt(seeds), for a sky with a bright sun disc off every axis.
TEST(Environment, SkySunsAreAnUnbiasedEstimateOfTheSkysDirectLight) {
    Image map(16, 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x) map.at(x, y) = Color(0.2f + 0.1f * y + 0.05f * (x % 5));
    map.at(5, 2) = Color(400.0f);
    const Environment sky = Environment::from_map(map, 1.0f);
    for (const vec3& n : {vec3(0, 1, 0), glm::normalize(vec3(1, 1, 0.5f)), glm::normalize(vec3(-0.3f, -1, 0.2f))}) {
        const double exact = sky_irradiance(sky, n);
        double sum = 0.0, single_error = 0.0;
        const int seeds = 400;
        for (int k = 0; k < seeds; ++k) {
            const double e = sun_irradiance(sample_sky_suns(sky, 16, 100 + k), n);
            sum += e;
            single_error += std::abs(e - exact) / seeds;
        }
        EXPECT_GT(single_error, 1e-3 * exact);  // one estimate is noisy...
        EXPECT_NEAR(sum / seeds, exact, std::max(4.0 * single_error / std::sqrt(seeds), 2e-3 * exact));  // ...not biased
    }
}

// A sun's column is (rho / pi) E max(0, n . -w) V: exact to float precision in the full render, the
// rows of MRCS and the random baseline.
TEST(Sun, PlaneUnderASunShowsRhoOverPiTimesECos) {
    Scene scene = test::plane(0.7f);
    const vec3 w = glm::normalize(vec3(0.4f, -1.0f, 0.3f));
    scene.directional_lights.push_back({w, Color(3.0f, 2.0f, 1.0f)});
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 32, 24);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    VplOptions o;
    o.levels = 0;
    const VplSet vpls = generate_vpls(tracer, o);
    ASSERT_EQ(vpls.vpls.size(), 1u);
    const FullRenderResult full = render_full(tracer, g, vpls.vpls, ShadingOptions{0.5f}, false);
    const double cos = -w.y;
    std::vector<float> row(3);
    for (size_t p = 0; p < full.radiance.size(); ++p) {
        EXPECT_NEAR(full.radiance[p].x, 0.7 / kPi * 3.0 * cos, 1e-6) << p;
        EXPECT_NEAR(full.radiance[p].z, 0.7 / kPi * 1.0 * cos, 1e-6) << p;
        pixel_row(tracer, g, static_cast<uint32_t>(p), vpls.vpls, 0.25f, row.data());
        EXPECT_EQ(row[0], static_cast<float>(full.radiance[p].x));
    }
    EXPECT_EQ(full.shadow_rays, 32u * 24u);
    // One sun drawn `columns` times keeps its whole irradiance.
    const std::vector<Vpl> drawn = sample_random_vpls(vpls.vpls, 10, 3, scene_radius(scene));
    ASSERT_EQ(drawn.size(), 1u);
    EXPECT_NEAR(drawn[0].flux.x, 3.0f, 1e-5f);
}

TEST(Sun, ABlockerCastsAParallelShadow) {
    Scene scene = test::plane(0.5f);
    const uint32_t m = scene.add_material(Material{"blocker", Color(0.5f), -1, Color(0.0f)});
    test::add_quad(scene, {-0.5f, 1, -0.5f}, {0, 0, 1}, {1, 0, 0}, m);
    // 45 degrees in x: the shadow of the square at height 1 is shifted by 1 along +x.
    scene.directional_lights.push_back({glm::normalize(vec3(1, -1, 0)), Color(1.0f)});
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 64, 48);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    VplOptions o;
    o.levels = 0;
    const FullRenderResult r = render_full(tracer, g, generate_vpls(tracer, o).vpls, ShadingOptions{}, false);
    int shadowed = 0, lit = 0;
    for (size_t i = 0; i < g.size(); ++i) {
        const vec3 p = g.position[i];
        if (p.y > 0.5f) continue;
        const bool in_shadow = std::abs(p.x - 1.0f) < 0.48f && std::abs(p.z) < 0.48f;
        const bool clear = std::abs(p.x - 1.0f) > 0.52f || std::abs(p.z) > 0.52f;
        if (in_shadow) {
            EXPECT_EQ(r.radiance[g.pixel[i]].x, 0.0) << p.x << "," << p.z;
            ++shadowed;
        } else if (clear) {
            EXPECT_NEAR(r.radiance[g.pixel[i]].x, 0.5 / kPi * std::sqrt(0.5), 1e-6) << p.x << "," << p.z;
            ++lit;
        }
    }
    EXPECT_GT(shadowed, 20);
    EXPECT_GT(lit, 1000);
}

// The ortho grid hands on the irradiance over each cell, E (2R/G)^2: on a plane under a sun
// straight down, the cells whose centre lies over the plane (cell centres), or in expectation the
// plane's area (jittered).
TEST(Sun, OrthographicGridDepositsTheIrradianceOverEachCell) {
    Scene scene = test::plane(0.6f);  // 100 x 100: R = 50 sqrt 2, the grid is 141 wide
    scene.directional_lights.push_back({vec3(0, -1, 0), Color(2.0f)});
    scene.finalize();
    const RayTracer tracer(scene);
    const float r = scene_radius(scene), cell = 2 * r / 32;
    VplOptions o;
    o.levels = 1;
    o.sun_grid = 32;
    const VplSet centres = generate_vpls(tracer, o);
    EXPECT_EQ(centres.rays, 32u * 32u);
    EXPECT_EQ(centres.per_level[1], 22u * 22u);  // centres -r + (i + 1/2) cell within 50 of 0: i = 5..26
    for (size_t j = 1; j < centres.vpls.size(); ++j) {
        const Vpl& v = centres.vpls[j];
        EXPECT_NEAR(v.flux.x, 0.6f * 2.0f * cell * cell, 1e-5f * v.flux.x);
        EXPECT_EQ(v.normal, vec3(0, 1, 0));  // faces the light
        EXPECT_EQ(v.level, 1);
    }
    o.jitter = true;
    double flux = 0.0;
    const int seeds = 10;
    for (int k = 0; k < seeds; ++k) {
        o.seed = 1 + k;
        const VplSet jittered = generate_vpls(tracer, o);
        for (const Vpl& v : jittered.vpls) flux += v.level == 1 ? v.flux.x / seeds : 0.0;
    }
    EXPECT_NEAR(flux, 0.6 * 2.0 * 100 * 100, 0.02 * 0.6 * 2.0 * 100 * 100);
}

// A sky bright only towards +X lights a quad facing +X and leaves one facing -X black.
TEST(Environment, SkyTowardsPlusXLightsOnlyThePlusXFace) {
    Scene s;
    const uint32_t m = s.add_material(Material{"grey", Color(0.5f), -1, Color(0.0f)});
    test::add_quad(s, {1, -0.5f, 0.5f}, {0, 0, -1}, {0, 1, 0}, m);    // at x = 1, facing +X
    test::add_quad(s, {-1, -0.5f, -0.5f}, {0, 0, 1}, {0, 1, 0}, m);   // at x = -1, facing -X
    s.finalize();
    const RayTracer tracer(s);
    Image map(16, 8);
    for (int y = 3; y <= 4; ++y)
        for (int x = 3; x <= 4; ++x) map.at(x, y) = Color(10.0f);  // around u = 0.25, v = 0.5: +X
    const Environment sky = Environment::from_map(map, 1.0f);
    VplOptions o;
    o.levels = 0;
    o.env_lights = 64;
    const VplSet vpls = generate_vpls(tracer, o, &sky);
    ASSERT_GT(vpls.vpls.size(), 0u);
    for (const Vpl& v : vpls.vpls) EXPECT_GT(-v.normal.x, 0.49f);  // every sky sun shines from +X
    // Gather points on both quads, facing out.
    GatherPoints g;
    g.width = 2;
    g.height = 1;
    g.position = {vec3(1, 0, 0), vec3(-1, 0, 0)};
    g.shading_normal = g.geometric_normal = {vec3(1, 0, 0), vec3(-1, 0, 0)};
    g.weight = {Color(0.5f * kInvPi), Color(0.5f * kInvPi)};
    g.brdf = {lambertian_brdf(Color(0.5f)), lambertian_brdf(Color(0.5f))};
    g.outgoing = g.shading_normal;
    g.pixel = {0, 1};
    g.tile_begin = {0, 2};
    const FullRenderResult r = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);
    EXPECT_GT(r.radiance[0].x, 0.1);
    EXPECT_EQ(r.radiance[1].x, 0.0);
}

// An open plane under a constant sky L receives irradiance pi L: it shows rho L.
TEST(Environment, OpenPlaneUnderAConstantSkyShowsRhoL) {
    const Scene scene = test::plane(0.6f);
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 16, 12);
    const Environment sky = Environment::constant(Color(2.0f, 1.0f, 0.5f));
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1, &sky);
    VplOptions o;
    o.levels = 0;
    const VplSet vpls = generate_vpls(tracer, o, &sky);
    EXPECT_EQ(vpls.vpls.size(), 1024u);
    const FullRenderResult r = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);
    for (size_t p = 0; p < r.radiance.size(); ++p) {
        EXPECT_NEAR(r.radiance[p].x, 0.6 * 2.0, 0.01 * 1.2) << p;
        EXPECT_NEAR(r.radiance[p].z, 0.6 * 0.5, 0.01 * 0.3) << p;
        EXPECT_EQ(g.emission[p], Color(0.0f));  // every pixel sees the plane
    }
}

// A courtyard: ground, a wall and a block, lit by a low sun and a sky map with a gradient.
Scene courtyard() {
    Scene s;
    const uint32_t ground = s.add_material(Material{"ground", Color(0.5f, 0.45f, 0.4f), -1, Color(0.0f)});
    const uint32_t wall = s.add_material(Material{"wall", Color(0.7f), -1, Color(0.0f)});
    test::add_quad(s, {-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, ground);
    test::add_quad(s, {-2, 0, -1}, {4, 0, 0}, {0, 1.5f, 0}, wall);  // facing +z
    const float b = 0.4f;                                           // a block on the ground
    test::add_quad(s, {-b, 0, b}, {2 * b, 0, 0}, {0, 2 * b, 0}, wall);
    test::add_quad(s, {b, 0, b}, {0, 0, -2 * b}, {0, 2 * b, 0}, wall);
    test::add_quad(s, {-b, 0, -b}, {0, 0, 2 * b}, {0, 2 * b, 0}, wall);
    test::add_quad(s, {-b, 2 * b, b}, {2 * b, 0, 0}, {0, 0, -2 * b}, wall);
    s.directional_lights.push_back({glm::normalize(vec3(-0.5f, -0.6f, -0.6f)), Color(2.0f, 1.8f, 1.5f)});
    Camera c;
    c.camera_to_world = glm::inverse(glm::lookAt(vec3(1.2f, 2.2f, 3.5f), vec3(0, 0.3f, 0), vec3(0, 1, 0)));
    c.yfov = 1.0f;
    s.cameras.push_back(c);
    s.finalize();
    return s;
}

Environment gradient_sky() {
    Image map(32, 16);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) map.at(x, y) = y < 8 ? Color(0.3f, 0.45f, 0.8f) * (1.0f - y / 10.0f) : Color(0.15f);
    return Environment::from_map(map, 1.0f);
}

dvec3 mean_of_lit_pixels(const std::vector<dvec3>& radiance, const std::vector<Color>& emission, int& count) {
    dvec3 sum(0.0);
    count = 0;
    for (size_t p = 0; p < radiance.size(); ++p)
        if (is_black(emission[p])) sum += radiance[p] - dvec3(emission[p]), ++count;
    return sum / static_cast<double>(std::max(1, count));
}

// Levels 0 and 1 against --max-bounces 0 and 1: the same transport of sun and sky, unclamped.
TEST(Sky, SunAndSkyAgreeWithThePathTracer) {
    ThreadScope threads(0);
    const Scene scene = courtyard();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 40, 30);
    const Environment sky = gradient_sky();
    const GatherPoints g = make_gather_points(tracer, camera, 4, 1, &sky);
    double direct = 0.0;
    for (int bounces : {0, 1}) {
        VplOptions o;
        o.levels = bounces;
        o.env_lights = 256;
        o.sun_grid = 48;
        o.jitter = true;
        o.hemicube = {8};
        const VplSet vpls = generate_vpls(tracer, o, &sky);
        const FullRenderResult vpl = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);
        PathTracerOptions pt;
        pt.spp = 64;
        pt.max_bounces = bounces;
        pt.sky = &sky;
        const PathTracerResult path = render_path_traced(tracer, camera, pt, false);
        int n_vpl = 0, n_path = 0;
        const dvec3 mean_vpl = mean_of_lit_pixels(vpl.radiance, g.emission, n_vpl);
        const dvec3 mean_path = mean_of_lit_pixels(path.radiance, path.emission, n_path);
        EXPECT_GT(n_vpl, 300);
        EXPECT_LT(n_vpl, 40 * 30 - 50);  // some pixels see the sky
        EXPECT_NEAR(n_vpl, n_path, 20);  // box-filtered edges differ a little
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean_vpl[c] / mean_path[c], 1.0, 0.02) << "bounces " << bounces << " channel " << c;
        if (bounces == 0) direct = mean_path.y;
        else EXPECT_GT(mean_path.y, 1.05 * direct);  // the bounce is a real share of the light (about 10%)
    }
}

// MRCS clusters suns, sky suns and their bounces with the rest: a small error against the full render.
TEST(Sky, MrcsOnASunAndSkyHasASmallErrorAgainstTheFullRender) {
    ThreadScope threads(0);
    const Scene scene = courtyard();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 48, 36);
    const Environment sky = gradient_sky();
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1, &sky);
    VplOptions o;
    o.levels = 1;
    o.env_lights = 256;
    o.sun_grid = 32;
    const VplSet vpls = generate_vpls(tracer, o, &sky);
    const float clamp = 0.02f * scene.bounds().diagonal();
    Image emission(g.width, g.height);
    emission.pixels = g.emission;
    const Image full = to_image(g.width, g.height, render_full(tracer, g, vpls.vpls, ShadingOptions{clamp}, false).radiance);
    MrcsOptions m;
    m.rows.rows = 100;
    m.clustering.columns = 300;
    const MrcsResult r = render_mrcs(tracer, g, vpls.vpls, m, clamp, false);
    const double error = compare_images(to_image(g.width, g.height, r.render.radiance), full, {&emission}).relative_rmse;
    // The baseline at the same column count: clustering must beat it.
    const std::vector<Vpl> drawn = sample_random_vpls(vpls.vpls, 300, 1, scene_radius(scene));
    const double random_error =
        compare_images(to_image(g.width, g.height, render_full(tracer, g, drawn, ShadingOptions{clamp}, false).radiance),
                       full, {&emission})
            .relative_rmse;
    EXPECT_LT(error, 0.06);
    EXPECT_GT(error, 0.0);
    EXPECT_LT(error, 0.5 * random_error);
    bool sun_representative = false;
    for (const Vpl& v : r.scaled_vpls) sun_representative |= v.kind == Vpl::Kind::Directional;
    EXPECT_TRUE(sun_representative);
}

TEST(Overlay, SunsAreMarkedWhereTheirDirectionMeetsTheImage) {
    Camera c;  // at the origin, looking along -Z
    const ImageCamera camera(c, 40, 20);
    const vec2 ahead = camera.direction_marker(vec3(0, 0, -1));
    EXPECT_NEAR(ahead.x, 20.0f, 1e-4f);
    EXPECT_NEAR(ahead.y, 10.0f, 1e-4f);
    const vec3 inside = glm::normalize(vec3(0.1f, 0.05f, -1.0f));
    const std::optional<vec2> projected = camera.project(inside * 10.0f);
    ASSERT_TRUE(projected.has_value());
    EXPECT_NEAR(glm::length(camera.direction_marker(inside) - *projected), 0.0f, 1e-3f);
    const vec2 right = camera.direction_marker(vec3(1, 0, 0));  // in the image plane: the right border
    EXPECT_NEAR(right.x, 39.0f, 1e-4f);
    EXPECT_NEAR(right.y, 10.0f, 1e-4f);
    const vec2 behind_up = camera.direction_marker(glm::normalize(vec3(0, 1, 1)));  // behind, leaning up
    EXPECT_NEAR(behind_up.x, 20.0f, 1e-4f);
    EXPECT_NEAR(behind_up.y, 0.0f, 1e-4f);

    Vpl sun;
    sun.kind = Vpl::Kind::Directional;
    sun.normal = vec3(-1, 0, 0);  // travels along -x: the sun is towards +x
    const std::vector<uint8_t> rgb = draw_vpl_overlay(Image(40, 20), 0.0f, camera, {sun});
    const uint8_t* p = &rgb[3 * (10 * 40 + 38)];
    EXPECT_EQ(glm::u8vec3(p[0], p[1], p[2]), level_colour(0));
}

}  // namespace
}  // namespace mrcs
