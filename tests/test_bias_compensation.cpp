// --bias-compensation (docs/DESIGN.md section 3): clamped VPL light plus its compensation converges to
// the unclamped transport, what the path tracer converges to at the same depth.
#include "mrcs/bias_compensation.h"
#include "mrcs/method.h"

#include "mrcs/full_renderer.h"
#include "mrcs/mrcs.h"
#include "mrcs/path_tracer.h"
#include "mrcs/random_lights.h"
#include "mrcs/threading.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace mrcs {
namespace {

namespace fs = std::filesystem;

double sum_of_channels(const std::vector<dvec3>& values) {
    double sum = 0.0;
    for (const dvec3& v : values) sum += v.x + v.y + v.z;
    return sum;
}

struct Spread {
    double mean = 0.0, standard_error = 0.0;
};

Spread spread_of(const std::vector<double>& xs) {
    Spread s;
    for (double x : xs) s.mean += x / xs.size();
    double var = 0.0;
    for (double x : xs) var += (x - s.mean) * (x - s.mean) / (xs.size() - 1);
    s.standard_error = std::sqrt(var / xs.size());
    return s;
}

// The closed box seen from inside through a wide lens, corners and all.
Scene wide_view_of_a_closed_box() {
    Scene s = test::closed_box(0.8f, Color(15.0f));
    s.cameras[0].yfov = 1.6f;
    return s;
}

// The box under a heavy clamp (0.3 of its diagonal: every corner and most of each wall lie
// within r of another surface).
struct ClampedBox {
    ThreadScope threads{0};
    Scene scene = wide_view_of_a_closed_box();
    RayTracer tracer{scene};
    ImageCamera camera{scene.cameras[0], 16, 16};
    float clamp = 0.3f * scene.bounds().diagonal();

    // Which lights an image is rendered from: every VPL, the random baseline's 300 or MRCS's 100
    // scaled ones (MRCS is unbiased while no column is dropped).
    enum class Lights { All, Random, Mrcs };

    // One VPL estimate of the given seed (VPLs by random directions, so unbiased over seeds, and
    // box-filtered pixels): the mean pixel, over the channels, clamped and with its compensation.
    std::pair<double, double> vpl_means(int levels, uint64_t seed, Lights which) const {
        VplOptions o;
        o.levels = levels;
        o.area_samples = 16;
        o.hemicube = {2};  // 12 rays per VPL: small sets, noisy ones averaged over many seeds
        o.sampling = VplSampling::Random;
        o.seed = seed;
        const VplSet vpls = generate_vpls(tracer, o);
        const GatherPoints g = make_gather_points(tracer, camera, 4, seed);
        std::vector<Vpl> lights = vpls.vpls;
        std::vector<dvec3> clamped;
        if (which == Lights::Mrcs) {
            MrcsOptions m;
            m.rows.rows = 16;
            m.rows.estimator = RowEstimator::Block;
            m.rows.block_samples = 4;
            m.clustering.columns = 100;
            m.seed = seed;
            MrcsResult r = render_mrcs(tracer, g, vpls.vpls, m, clamp, false);
            EXPECT_EQ(r.clustering.dropped_columns, 0u);
            lights = std::move(r.scaled_vpls);
            clamped = std::move(r.render.radiance);
        } else {
            if (which == Lights::Random) lights = sample_random_vpls(vpls.vpls, 300, seed, scene_radius(scene));
            clamped = render_full(tracer, g, lights, ShadingOptions{clamp}, false).radiance;
        }
        const CompensationResult c = compensate_bias(tracer, scene, g, lights, {clamp, levels, seed}, false);
        const double pixels = 16.0 * 16.0;
        return {sum_of_channels(clamped) / pixels, (sum_of_channels(clamped) + sum_of_channels(c.value)) / pixels};
    }

    // A small deterministic two-level VPL set.
    VplSet two_bounce_vpls() const {
        VplOptions o;
        o.levels = 2;
        o.area_samples = 8;
        o.hemicube = {4};
        return generate_vpls(tracer, o);
    }

    // The path tracer's mean pixel without the emission seen directly, over the channels.
    double path_mean(int bounces, uint64_t seed) const {
        PathTracerOptions pt;
        pt.spp = 16;
        pt.max_bounces = bounces;
        pt.seed = seed;
        const PathTracerResult r = render_path_traced(tracer, camera, pt, false);
        double sum = sum_of_channels(r.radiance);
        for (const Color& e : r.emission) sum -= e.r + e.g + e.b;
        return sum / r.radiance.size();
    }
};

// Over seeds 1..K the clamped render falls short of the path tracer by far more than the noise,
// and the compensated one matches it within four standard errors of the difference of the means.
void expect_compensation_restores_the_path_tracers_mean(int levels, ClampedBox::Lights lights) {
    const ClampedBox box;
    constexpr int kSeeds = 32;
    std::vector<double> clamped, compensated, path;
    for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
        const auto [c, k] = box.vpl_means(levels, seed, lights);
        clamped.push_back(c);
        compensated.push_back(k);
        path.push_back(box.path_mean(levels, 100 + seed));
    }
    const Spread c = spread_of(clamped), k = spread_of(compensated), p = spread_of(path);
    const double tolerance = 4.0 * std::hypot(k.standard_error, p.standard_error);
    std::printf("levels %d, lights %d: path %.5f +- %.5f, clamped %.5f +- %.5f, compensated %.5f +- %.5f, "
                "tolerance %.5f\n", levels, static_cast<int>(lights), p.mean, p.standard_error, c.mean, c.standard_error, k.mean,
                k.standard_error, tolerance);
    const double shortfall = p.mean - c.mean;
    EXPECT_GT(shortfall, 0.05 * p.mean);
    EXPECT_LT(tolerance, 0.25 * shortfall);  // the check below could see a quarter of the loss left over
    EXPECT_NEAR(k.mean, p.mean, tolerance);
}

TEST(BiasCompensation, OneBounceConvergesToThePathTracerWhereTheClampedRenderFallsShort) {
    expect_compensation_restores_the_path_tracers_mean(1, ClampedBox::Lights::All);
}

// The recursion: the light of level-1 VPLs removed at the surfaces the gather rays find.
TEST(BiasCompensation, TwoBouncesConvergeToThePathTracerThroughTheRecursion) {
    expect_compensation_restores_the_path_tracers_mean(2, ClampedBox::Lights::All);
}

// With the random baseline's or MRCS's scaled VPLs as the lights, at x and at the surfaces
// gathered from.
TEST(BiasCompensation, TheRandomBaselinesScaledVplsConvergeToThePathTracerToo) {
    expect_compensation_restores_the_path_tracers_mean(2, ClampedBox::Lights::Random);
}

TEST(BiasCompensation, MrcssScaledRepresentativesConvergeToThePathTracerToo) {
    expect_compensation_restores_the_path_tracers_mean(2, ClampedBox::Lights::Mrcs);
}

// Over a plane nothing is near enough to gather from: what the clamp removed from a point light is
// added back exactly, and a sun (never clamped) gets nothing; the sum is the unclamped render.
TEST(BiasCompensation, APointLightsRemovedShareIsAddedBackExactlyAndASunsIsZero) {
    ThreadScope threads(0);
    const Scene scene = test::plane(0.7f);
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 32, 24);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    Vpl point, sun;
    point.kind = Vpl::Kind::Point;
    point.position = vec3(-0.4f, 0.5f, 0.1f);
    point.flux = Color(4.0f * kPi * 3.0f);
    sun.kind = Vpl::Kind::Directional;
    sun.normal = glm::normalize(vec3(0.3f, -1.0f, 0.2f));
    sun.flux = Color(0.5f);
    const float clamp = 0.9f;
    const std::vector<Vpl> lights{point, sun};
    const FullRenderResult clamped = render_full(tracer, g, lights, ShadingOptions{clamp}, false);
    const FullRenderResult unclamped = render_full(tracer, g, lights, ShadingOptions{}, false);
    const CompensationResult c = compensate_bias(tracer, scene, g, lights, {clamp, 1, 1}, false);
    std::vector<dvec3> sum = clamped.radiance;
    for (size_t i = 0; i < g.size(); ++i) sum[g.pixel[i]] += c.value[i];
    int compensated = 0;
    for (size_t p = 0; p < sum.size(); ++p) {
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(sum[p][k], unclamped.radiance[p][k], 1e-5 * unclamped.radiance[p][k]) << p;
        compensated += clamped.radiance[p].x < 0.999 * unclamped.radiance[p].x;
    }
    EXPECT_GT(compensated, 50);  // the pixels within r of the light
    EXPECT_GE(c.rays, g.size());  // a gather ray each, and a shadow ray per pixel within r
}

TEST(BiasCompensation, WithoutAClampItAddsNothingAndTracesNothing) {
    const ClampedBox box;
    const VplSet vpls = box.two_bounce_vpls();
    const GatherPoints g = make_gather_points(box.tracer, box.camera, 1, 1);
    const CompensationResult c = compensate_bias(box.tracer, box.scene, g, vpls.vpls, {0.0f, 2, 1}, false);
    ASSERT_EQ(c.value.size(), g.size());
    for (const dvec3& v : c.value) EXPECT_EQ(v, dvec3(0.0));
    EXPECT_EQ(c.rays, 0u);
}

// The same values for 1 and 2 threads, and for gather points split into other ranges than tiles
// (as ranks would split them).
TEST(BiasCompensation, ValuesDependOnNeitherThreadsNorHowTheGatherPointsAreSplit) {
    const ClampedBox box;
    const VplSet vpls = box.two_bounce_vpls();
    const GatherPoints g = make_gather_points(box.tracer, box.camera, 2, 1);
    const CompensationOptions options{box.clamp, 2, 7};
    CompensationResult one, two;
    {
        ThreadScope threads(1);
        one = compensate_bias(box.tracer, box.scene, g, vpls.vpls, options, false);
    }
    {
        ThreadScope threads(2);
        two = compensate_bias(box.tracer, box.scene, g, vpls.vpls, options, false);
    }
    EXPECT_GT(one.rays, g.size());
    EXPECT_EQ(one.rays, two.rays);
    ASSERT_EQ(one.value, two.value);
    std::vector<dvec3> split(g.size());
    uint64_t rays = 0;
    for (uint32_t begin = 0; begin < g.size(); begin += 37) {
        const uint32_t end = std::min<uint32_t>(static_cast<uint32_t>(g.size()), begin + 37);
        rays += compensate_tile(box.tracer, box.scene, g, begin, end, vpls.vpls, options, split.data() + begin);
    }
    EXPECT_EQ(rays, one.rays);
    EXPECT_EQ(split, one.value);
}

std::string out_dir() { return test::out_dir("bias_compensation"); }

using test::bytes;

test::RunResult run_mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }

const std::string kSmall = " --width 24 --height 24 --area-samples 16 --hemicube 4 --levels 1 --clamp-distance 0.2";

// The report counts the compensation's rays in total and names the flag; a study takes it as a key.
TEST(BiasCompensation, ReportsCountItsRaysAndStudiesTakeTheFlag) {
    const std::string dir = out_dir(), scene = test::scene_path("cornell_box");
    for (const std::string method : {"full", "mrcs", "random"}) {
        const std::string base = dir + "/" + method;
        const std::string own = method == "mrcs" ? " --rows 20 --columns 60" : method == "random" ? " --columns 60" : "";
        const std::string args = "render " + scene + kSmall + own + " --method " + method;
        ASSERT_EQ(run_mrcs(args + " -o " + base + "_plain.exr").status, 0);
        ASSERT_EQ(run_mrcs(args + " --bias-compensation -o " + base + ".exr").status, 0);
        const nlohmann::json plain = nlohmann::json::parse(bytes(base + "_plain.json"));
        const nlohmann::json r = nlohmann::json::parse(bytes(base + ".json"));
        EXPECT_EQ(r["parameters"]["bias-compensation"], true) << method;
        EXPECT_EQ(plain["parameters"]["bias-compensation"], false) << method;
        const nlohmann::json& rays = r["shadow_rays"];
        EXPECT_GT(rays["compensation"].get<uint64_t>(), 0u) << method;
        EXPECT_EQ(plain["shadow_rays"]["compensation"], 0u) << method;
        EXPECT_EQ(rays["total"].get<uint64_t>(),
                  rays["rows"].get<uint64_t>() + rays["columns"].get<uint64_t>() + rays["compensation"].get<uint64_t>());
        EXPECT_TRUE(r["timings"].contains("compensation"));
        // The same VPLs, gather points and MRCS choices: the compensation only adds light.
        for (int c = 0; c < 3; ++c)
            EXPECT_GT(r["mean_radiance"][c].get<double>(), plain["mean_radiance"][c].get<double>()) << method;
    }
    const test::RunResult path = run_mrcs("render " + scene + " --method path --bias-compensation -o " + dir + "/p.exr");
    const std::string& err = path.err;
    EXPECT_NE(path.status, 0);
    EXPECT_NE(err.find("--bias-compensation is not read by --method path (it is read by " + method_names(MethodInput::Vpls) + ")"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;

    const nlohmann::json study = {
        {"output", "out"},
        {"defaults", {{"scene", scene}, {"width", 24}, {"height", 24}, {"area-samples", 16}, {"hemicube", 4},
                      {"levels", 1}, {"clamp-distance", 0.2}}},
        {"runs", {{{"id", "full"}, {"method", "full"}, {"bias-compensation", true}}}}};
    std::ofstream(dir + "/study.json") << study.dump(2);
    fs::remove_all(dir + "/out");
    ASSERT_EQ(run_mrcs("batch " + dir + "/study.json").status, 0);
    const nlohmann::json run = nlohmann::json::parse(bytes(dir + "/out/full.json"));
    EXPECT_EQ(run["parameters"]["bias-compensation"], true);
    EXPECT_EQ(run["shadow_rays"]["compensation"], nlohmann::json::parse(bytes(dir + "/full.json"))["shadow_rays"]["compensation"]);
    EXPECT_EQ(bytes(dir + "/out/full.exr"), bytes(dir + "/full.exr"));  // the study's run is the render command's
    const nlohmann::json rows = nlohmann::json::parse(bytes(dir + "/out/results.json"));
    EXPECT_EQ(rows[0]["bias-compensation"], true);
    EXPECT_GT(rows[0]["time_compensation"].get<double>(), 0.0);
}

}  // namespace
}  // namespace mrcs
