// LightSlice (docs/DESIGN.md section 14): slices, its limits (one slice is MRCS with one row, one
// cluster per VPL is the full render), unbiasedness over seeds, thread independence, and the method
// end to end (flags, report, overlay, bad input).
#include "mrcs/lightslice.h"

#include "mrcs/gltf_loader.h"
#include "mrcs/mrcs.h"
#include "mrcs/threading.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace mrcs {
namespace {

struct Rendered {
    Scene scene;
    RayTracer tracer{scene};
    ImageCamera camera;
    GatherPoints gather;
    VplSet vpls;
    float clamp;

    Rendered(Scene s, int width, int height, int area_samples, int hemicube)
        : scene(std::move(s)), camera(scene.cameras[0], width, height) {
        gather = make_gather_points(tracer, camera, 1, 1);
        VplOptions o;
        o.area_samples = area_samples;
        o.hemicube = {hemicube};
        vpls = generate_vpls(tracer, o);
        clamp = 0.05f * scene.bounds().diagonal();
    }
    LightSliceResult lightslice(const LightSliceOptions& o) const {
        return render_lightslice(tracer, gather, vpls.vpls, o, clamp, scene.bounds().diagonal(), false);
    }
    std::vector<dvec3> full() const { return render_full(tracer, gather, vpls.vpls, ShadingOptions{clamp}, false).radiance; }
};

LightSliceOptions options(int slices, int neighbours, int columns, int slice_columns, uint64_t seed) {
    LightSliceOptions o;
    o.slices = slices;
    o.neighbours = neighbours;
    o.clustering.columns = columns;
    o.slice_columns = slice_columns;
    o.seed = seed;
    return o;
}

TEST(LightSlice, SlicesPartitionTheGatherPointsIntoBalancedNonEmptyGroups) {
    const Rendered r(load_gltf(test::scene_path("cornell_box")), 24, 20, 4, 2);
    const size_t n = r.gather.size();
    for (int s : {1, 2, 7, 16, 33}) {
        const Slicing slicing = make_slices(r.gather, s, r.scene.bounds().diagonal());
        ASSERT_EQ(slicing.points.size(), static_cast<size_t>(s));
        size_t total = 0;
        for (size_t k = 0; k < slicing.points.size(); ++k) {
            EXPECT_GE(slicing.points[k].size() + 1, n / s);
            EXPECT_LE(slicing.points[k].size(), n / s + 2);
            for (uint32_t i : slicing.points[k]) EXPECT_EQ(slicing.slice_of_point[i], k);
            total += slicing.points[k].size();
        }
        EXPECT_EQ(total, n);
        const auto near = slice_neighbourhoods(slicing, 3);
        for (size_t k = 0; k < near.size(); ++k) {
            EXPECT_EQ(near[k].size(), std::min<size_t>(4, s));
            EXPECT_TRUE(std::find(near[k].begin(), near[k].end(), k) != near[k].end());
        }
    }
    EXPECT_THROW(make_slices(r.gather, static_cast<int>(n) + 1, 1.0f), Error);
}

TEST(LightSlice, AClusterWithColumnsItsRowsMissKeepsThemAChance) {
    // Cluster {0, 1, 2}: the slice's rows see 0 and 1 only; cluster {3, 4}: both.
    const std::vector<Cluster> clusters = {{0, 1, 2}, {3, 4}};
    const std::vector<double> local = {1.0, 3.0, 0.0, 2.0, 6.0}, global = {1.0, 1.0, 2.0, 4.0, 4.0};
    const std::vector<double> w = slice_weights(clusters, local, global);
    EXPECT_GT(w[2], 0.0);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
    EXPECT_NEAR(w[2], 0.1 * 2.0 / 4.0, 1e-12);
    EXPECT_EQ(w[3], 2.0);  // all seen: the local norms themselves
    EXPECT_EQ(w[4], 6.0);
}

// A closed box 4 pixels wide: every pixel has one gather point and the gather points are in pixel
// order (tiles of 8x8 whose 4x4 quads are row-major), so MRCS's block of every pixel and LightSlice's
// slice of every gather point sum the same rows in the same order.
TEST(LightSlice, OneSliceWithoutRefinementIsMrcsWithOneRow) {
    const Rendered r(test::closed_box(0.6f, Color(20.0f)), 4, 8, 8, 4);
    ASSERT_EQ(r.gather.size(), 32u);
    for (uint64_t seed : {1, 2, 3}) {
        MrcsOptions m;
        m.rows.rows = 1;
        m.rows.estimator = RowEstimator::Block;
        m.rows.block_samples = 0;
        m.clustering.columns = 12;
        m.seed = seed;
        const MrcsResult mrcs = render_mrcs(r.tracer, r.gather, r.vpls.vpls, m, r.clamp, false);
        LightSliceOptions o = options(1, 0, 12, 12, seed);  // c_s = c: no refinement
        o.estimator = RowEstimator::Block;
        o.block_samples = 0;
        const LightSliceResult ls = r.lightslice(o);
        // Equal: the row (bit for bit), hence the clusters, the representatives (same keys) and the image.
        ASSERT_EQ(ls.matrix.R.rows(), 3);
        EXPECT_TRUE(ls.matrix.R == mrcs.matrix.R);
        EXPECT_EQ(ls.clustering.clusters, mrcs.clustering.clusters);
        ASSERT_EQ(ls.representatives.size(), 1u);
        ASSERT_EQ(ls.representatives[0].size(), mrcs.representatives.size());
        for (size_t k = 0; k < mrcs.representatives.size(); ++k) {
            EXPECT_EQ(ls.representatives[0][k].column, mrcs.representatives[k].column);
            EXPECT_EQ(ls.representatives[0][k].scale, mrcs.representatives[k].scale);
        }
        EXPECT_EQ(ls.render.radiance, mrcs.render.radiance);
        EXPECT_EQ(ls.render.shadow_rays, mrcs.render.shadow_rays);
    }
    // Point rows draw their one gather point from another stream than MRCS's pixel: only the
    // method is the same there, not the draw.
}

TEST(LightSlice, OneClusterPerVplIsTheFullRender) {
    const Rendered r(load_gltf(test::scene_path("cornell_box")), 24, 20, 8, 4);
    const int n = static_cast<int>(r.vpls.vpls.size());
    // Block rows over every gather point: a column is dropped only if it lights nothing at all.
    LightSliceOptions o = options(6, 2, n, n, 5);
    o.estimator = RowEstimator::Block;
    o.block_samples = 0;
    const LightSliceResult ls = r.lightslice(o);
    EXPECT_EQ(ls.render.radiance, r.full());
    for (const auto& reps : ls.representatives)
        for (const Representative& rep : reps) ASSERT_EQ(rep.scale, 1.0);
}

TEST(LightSlice, ThreadCountDoesNotChangeTheImage) {
    const Rendered r(load_gltf(test::scene_path("cornell_box")), 24, 20, 8, 4);
    const LightSliceOptions o = options(16, 3, 20, 40, 9);
    std::vector<dvec3> one, two;
    {
        ThreadScope t(1);
        one = r.lightslice(o).render.radiance;
    }
    {
        ThreadScope t(2);
        two = r.lightslice(o).render.radiance;
    }
    EXPECT_EQ(one, two);
}

// The light of each quadrant of the image, per channel: 12 sums that a biased estimate moves.
std::vector<double> quadrant_sums(const std::vector<dvec3>& radiance, int width, int height) {
    std::vector<double> sums(12, 0.0);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const int q = (y < height / 2 ? 0 : 2) + (x < width / 2 ? 0 : 1);
            for (int c = 0; c < 3; ++c) sums[3 * q + c] += radiance[static_cast<size_t>(y) * width + x][c];
        }
    return sums;
}

// Over `seeds` estimates scaled by `scale`: each quadrant sum's mean within 4.5 standard errors of the full render's.
::testing::AssertionResult unbiased(const std::vector<std::vector<double>>& estimates, const std::vector<double>& full,
                                    double scale) {
    const double k = static_cast<double>(estimates.size());
    for (size_t q = 0; q < full.size(); ++q) {
        double mean = 0.0, var = 0.0;
        for (const auto& e : estimates) mean += scale * e[q] / k;
        for (const auto& e : estimates) var += (scale * e[q] - mean) * (scale * e[q] - mean) / (k - 1.0);
        const double error = std::sqrt(var / k);
        if (std::abs(mean - full[q]) > 4.5 * error + 1e-9 * full[q])
            return ::testing::AssertionFailure() << "sum " << q << ": mean " << mean << ", full " << full[q]
                                                 << ", standard error " << error;
    }
    return ::testing::AssertionSuccess();
}

TEST(LightSlice, UnbiasedOverSeedsWhereATenPercentBiasIsNot) {
    const Rendered r(load_gltf(test::scene_path("cornell_box")), 16, 16, 8, 4);
    const std::vector<double> full = quadrant_sums(r.full(), 16, 16);
    std::vector<std::vector<double>> estimates;
    size_t dropped = 0;
    for (uint64_t seed = 0; seed < 64; ++seed) {
        const LightSliceResult ls = r.lightslice(options(32, 2, 10, 20, 100 + seed));  // refined: c_s = 2c
        dropped += ls.clustering.dropped_columns;
        estimates.push_back(quadrant_sums(ls.render.radiance, 16, 16));
    }
    EXPECT_EQ(dropped, 0u);  // else the expectation lacks the dropped columns' light
    EXPECT_TRUE(unbiased(estimates, full, 1.0));
    EXPECT_FALSE(unbiased(estimates, full, 1.1));
}

std::string out_dir() { return test::out_dir("lightslice_method"); }
test::RunResult mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }
nlohmann::json report(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

const std::string kCornell = " --width 24 --height 20 --area-samples 8 ";

TEST(LightSliceMethod, ReportsItsSlicesAndDrawsThemInTheOverlay) {
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    ASSERT_EQ(mrcs("render " + scene + kCornell +
                   "--method lightslice --slices 12 --slice-neighbours 2 --columns 20 --slice-columns 30 "
                   "--overlay " + d + "/slices.png --overlay-slice 3 -o " + d + "/ls.exr")
                  .status,
              0);
    const nlohmann::json j = report(d + "/ls.json");
    EXPECT_EQ(j["method"], "lightslice");
    EXPECT_EQ(j["parameters"]["slices"], 12);
    EXPECT_EQ(j["parameters"]["slice-neighbours"], 2);
    EXPECT_EQ(j["parameters"]["slice-columns"], 30);
    EXPECT_EQ(j["parameters"]["row-estimator"], "point");
    EXPECT_EQ(j["lightslice"]["slices"], 12);
    EXPECT_GE(j["lightslice"]["gather_points_per_slice"]["min"].get<int>(), 1);
    EXPECT_LE(j["lightslice"]["clusters_per_slice"]["max"].get<int>(), 30);
    EXPECT_GT(j["lightslice"]["clusters_per_slice"]["max"].get<int>(), 20);
    // One point per slice: at most S n row rays.
    EXPECT_GT(j["shadow_rays"]["rows"].get<double>(), 0.0);
    EXPECT_LE(j["shadow_rays"]["rows"].get<double>(), 12.0 * j["vpls"].get<double>());
    EXPECT_GT(test::bytes(d + "/slices.png").size(), 100u);
}

TEST(LightSliceMethod, WithOneClusterPerVplASunAndSkySunsGiveTheFullRendersImage) {
    // The sunroom's glTF sun and a constant sky's suns, shaded per slice.
    const std::string d = out_dir(), scene = test::scene_path("sunroom");
    const std::string flags = " --width 24 --height 16 --area-samples 4 --sun-grid 8 --env-color 0.5,0.6,0.9 --env-lights 8 ";
    ASSERT_EQ(mrcs("render " + scene + flags + "--method full -o " + d + "/sun_full.exr").status, 0);
    const test::RunResult ls = mrcs("render " + scene + flags +
                                    "--method lightslice --slices 5 --slice-neighbours 1 --columns 100000 "
                                    "--slice-columns 100000 --row-estimator block --block-samples all -o " + d +
                                    "/sun_ls.exr");
    ASSERT_EQ(ls.status, 0) << ls.err;
    EXPECT_GT(report(d + "/sun_full.json")["lights"]["directional"].get<int>(), 0);
    EXPECT_EQ(test::bytes(d + "/sun_ls.exr"), test::bytes(d + "/sun_full.exr"));
}

TEST(LightSliceMethod, WithOneClusterPerVplItsBiasCompensationIsTheFullRenders) {
    // Every slice's set is every VPL that lights a gather point, so each point is compensated
    // for the same lights as in the full render (none of the Cornell box's VPLs lights nothing).
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    const std::string flags = kCornell + "--bias-compensation --clamp-distance 0.1 ";
    ASSERT_EQ(mrcs("render " + scene + flags + "--method full -o " + d + "/bc_full.exr").status, 0);
    ASSERT_EQ(mrcs("render " + scene + flags +
                   "--method lightslice --slices 6 --columns 100000 --slice-columns 100000 --row-estimator block "
                   "--block-samples all -o " + d + "/bc_ls.exr")
                  .status,
              0);
    EXPECT_EQ(report(d + "/bc_ls.json")["lightslice"]["dropped_columns"], 0);
    EXPECT_GT(report(d + "/bc_ls.json")["shadow_rays"]["compensation"].get<double>(), 0.0);
    EXPECT_EQ(test::bytes(d + "/bc_ls.exr"), test::bytes(d + "/bc_full.exr"));
}

TEST(LightSliceMethod, TakesSeedsAndBiasCompensationAndRefusesBadInput) {
    const std::string d = out_dir(), scene = test::scene_path("cornell_box");
    const test::RunResult seeds = mrcs("render " + scene + kCornell +
                                       "--method lightslice --slices 8 --columns 20 --row-estimator block --seeds 3 -o " +
                                       d + "/seeds.exr");
    ASSERT_EQ(seeds.status, 0) << seeds.err;
    EXPECT_EQ(report(d + "/seeds.json")["seeds"]["relative_rmse"].size(), 3u);
    EXPECT_EQ(mrcs("render " + scene + kCornell + "--method lightslice --slices 8 --columns 20 --bias-compensation -o " +
                   d + "/b.exr")
                  .status,
              0);
    const test::RunResult many = mrcs("render " + scene + kCornell + "--method lightslice --slices 100000 -o " + d + "/x.exr");
    EXPECT_NE(many.status, 0);
    EXPECT_NE(many.err.find("--slices 100000 exceeds"), std::string::npos) << many.err;
    const test::RunResult zero = mrcs("render " + scene + kCornell + "--method lightslice --slices 0 -o " + d + "/x.exr");
    EXPECT_NE(zero.status, 0);
    EXPECT_NE(zero.err.find("--slices"), std::string::npos) << zero.err;
    const test::RunResult wrong = mrcs("render " + scene + kCornell + "--method mrcs --slices 8 -o " + d + "/y.exr");
    EXPECT_NE(wrong.status, 0);
    EXPECT_NE(wrong.err.find("--slices is not read by --method mrcs (it is read by lightslice)"), std::string::npos) << wrong.err;
}

}  // namespace
}  // namespace mrcs
