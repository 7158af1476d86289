#include "mrcs/mrcs.h"

#include "mrcs/compare.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/npy.h"
#include "mrcs/random_lights.h"
#include "mrcs/threading.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

#include <functional>
#include <set>

namespace mrcs {
namespace {

TEST(RowGrid, MakesExactlyRNearSquareBlocksCoveringEveryPixelOnce) {
    for (auto [w, h, r] : {std::tuple{64, 64, 300}, {100, 30, 7}, {640, 360, 300}, {5, 5, 25}, {13, 200, 40}}) {
        const std::vector<PixelBlock> blocks = make_block_grid(w, h, r, "--rows");
        ASSERT_EQ(blocks.size(), static_cast<size_t>(r));
        std::vector<int> covered(w * h, 0);
        for (const PixelBlock& b : blocks) {
            ASSERT_GT(b.width(), 0);
            ASSERT_GT(b.height(), 0);
            for (int y = b.y0; y < b.y1; ++y)
                for (int x = b.x0; x < b.x1; ++x) ++covered[y * w + x];
            if (w >= 64 && h >= 64) {
                const double aspect = static_cast<double>(b.width()) / b.height();
                EXPECT_GT(aspect, 0.5);
                EXPECT_LT(aspect, 2.0);
            }
        }
        for (int c : covered) ASSERT_EQ(c, 1);
    }
    EXPECT_THROW(make_block_grid(4, 4, 17, "--rows"), Error);
}

TEST(RowGrid, BlockSamplesAreDistinctStratifiedPixelsOfTheirBlock) {
    const std::vector<PixelBlock> blocks = make_block_grid(120, 80, 12, "--rows");
    RowOptions o;
    o.rows = 12;
    o.estimator = RowEstimator::Block;
    o.block_samples = 6;
    const auto pixels = choose_row_pixels(blocks, 120, o);
    for (size_t b = 0; b < blocks.size(); ++b) {
        ASSERT_EQ(pixels[b].size(), 6u);
        EXPECT_EQ(std::set<uint32_t>(pixels[b].begin(), pixels[b].end()).size(), 6u);
        for (uint32_t p : pixels[b]) {
            const int x = p % 120, y = p / 120;
            EXPECT_TRUE(x >= blocks[b].x0 && x < blocks[b].x1 && y >= blocks[b].y0 && y < blocks[b].y1);
        }
    }
    o.block_samples = 0;  // all
    EXPECT_EQ(choose_row_pixels(blocks, 120, o)[0].size(), static_cast<size_t>(blocks[0].width() * blocks[0].height()));
}

// A small Cornell box: every test below renders it.
struct SmallCornell {
    ThreadScope threads{0};
    Scene scene = load_gltf(test::scene_path("cornell_box"));
    RayTracer tracer{scene};
    ImageCamera camera{scene.cameras[0], 24, 24};
    GatherPoints gather = make_gather_points(tracer, camera, 1, 1);
    VplSet vpls;
    std::vector<dvec3> full;
    float clamp = 0.05f * scene.bounds().diagonal();

    explicit SmallCornell(int area_samples = 16, int hemicube = 4) {
        VplOptions o;
        o.area_samples = area_samples;
        o.hemicube = {hemicube};
        vpls = generate_vpls(tracer, o);
        full = render_full(tracer, gather, vpls.vpls, ShadingOptions{clamp}, false).radiance;
    }
    MrcsResult mrcs(const MrcsOptions& o) const { return render_mrcs(tracer, gather, vpls.vpls, o, clamp, false); }
    double error(const std::vector<dvec3>& estimate) const {
        return compare_images(to_image(24, 24, estimate), to_image(24, 24, full)).relative_rmse;
    }
};

TEST(Mrcs, PixelRowsSumToTheFullRender) {
    const SmallCornell s;
    std::vector<float> row(3 * s.vpls.vpls.size());
    for (uint32_t p = 0; p < 24 * 24; p += 7) {
        pixel_row(s.tracer, s.gather, p, s.vpls.vpls, s.clamp * s.clamp, row.data());
        dvec3 sum(0.0);
        for (size_t j = 0; j < s.vpls.vpls.size(); ++j) sum += dvec3(row[3 * j], row[3 * j + 1], row[3 * j + 2]);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c], s.full[p][c], 1e-5 * (1.0 + s.full[p][c])) << p;
    }
}

TEST(Mrcs, OneClusterPerVplIsExactlyTheFullRender) {
    const SmallCornell s;
    MrcsOptions o;
    o.rows.rows = 16;
    o.rows.estimator = RowEstimator::Block;
    o.rows.block_samples = 0;  // every pixel: a dropped column is one that lights no pixel at all
    o.clustering.columns = static_cast<int>(s.vpls.vpls.size());
    const MrcsResult m = s.mrcs(o);
    EXPECT_EQ(m.clustering.clusters.size() + m.clustering.dropped_columns, s.vpls.vpls.size());
    for (const Representative& r : m.representatives) EXPECT_EQ(r.scale, 1.0);
    ASSERT_EQ(m.render.radiance.size(), s.full.size());
    for (size_t p = 0; p < s.full.size(); ++p) ASSERT_EQ(m.render.radiance[p], s.full[p]) << "pixel " << p;
}

// An unbiased estimator: the mean of K estimates (seeds 1..K) converges to the full render like 1/sqrt(K).
void expect_unbiased_over_seeds(const SmallCornell& s, const std::function<std::vector<dvec3>(uint64_t)>& estimate) {
    std::vector<dvec3> sum(s.full.size(), dvec3(0.0));
    auto mean_error = [&](int k) {
        std::vector<dvec3> mean(sum.size());
        for (size_t p = 0; p < sum.size(); ++p) mean[p] = sum[p] / static_cast<double>(k);
        return s.error(mean);
    };
    double single = 0.0, after16 = 0.0;  // single: the mean error of one estimate
    for (int k = 1; k <= 64; ++k) {
        const std::vector<dvec3> e = estimate(1000 + k);
        single += s.error(e) / 64.0;
        for (size_t p = 0; p < sum.size(); ++p) sum[p] += e[p];
        if (k == 16) after16 = mean_error(16);
    }
    const double after64 = mean_error(64);
    EXPECT_GT(single, 0.05);  // one estimate from 24 of ~700 VPLs is far off...
    EXPECT_LT(after64, 0.2 * single);  // ...the mean of 64 is close (1/8 of it for an unbiased one),
    // and four times the seeds halves the error (1/sqrt(K)), within sampling noise.
    EXPECT_GT(after64 / after16, 0.3);
    EXPECT_LT(after64 / after16, 0.75);
}

// E[MRCS] = A.1 (docs/DESIGN.md section 4.5).
TEST(Mrcs, IsUnbiasedOverSeeds) {
    const SmallCornell s;
    MrcsOptions o;
    o.rows.rows = 16;
    o.rows.estimator = RowEstimator::Block;
    o.rows.block_samples = 0;  // no column is dropped, so the estimate is unbiased
    o.clustering.columns = 24;
    expect_unbiased_over_seeds(s, [&](uint64_t seed) {
        o.seed = seed;
        return s.mrcs(o).render.radiance;
    });
}

// The random baseline (docs/DESIGN.md section 4.7) is unbiased too.
TEST(RandomLights, IsUnbiasedOverSeeds) {
    const SmallCornell s;
    expect_unbiased_over_seeds(s, [&](uint64_t seed) {
        return render_full(s.tracer, s.gather, sample_random_vpls(s.vpls.vpls, 24, seed, scene_radius(s.scene)), ShadingOptions{s.clamp}, false)
            .radiance;
    });
}

TEST(Mrcs, EveryPhase1MethodAndBothEstimatorsGiveAGoodImage) {
    const SmallCornell s;
    for (RowEstimator estimator : {RowEstimator::Point, RowEstimator::Block})
        for (Phase1Method method : {Phase1Method::Sampling, Phase1Method::Farthest, Phase1Method::Uniform}) {
            MrcsOptions o;
            o.rows.rows = 36;
            o.rows.estimator = estimator;
            o.clustering.columns = 150;
            o.clustering.phase1_method = method;
            const MrcsResult m = s.mrcs(o);
            EXPECT_EQ(m.representatives.size(), 150u);
            EXPECT_EQ(m.clustering.phase1_clusters + m.clustering.phase2_clusters, 150u);
            EXPECT_LT(s.error(m.render.radiance), 0.1) << int(estimator) << " " << int(method);
            EXPECT_EQ(m.matrix.shadow_rays > 0, true);
        }
}

TEST(Mrcs, ThreeHundredRowsAndNineHundredColumnsAreWithinTwoPercentOnTheCornellBox) {
    // The bar, on a small image: >= 10k VPLs, point rows.
    ThreadScope threads(0);
    const Scene scene = load_gltf(test::scene_path("cornell_box"));
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 64, 64);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    VplOptions vo;
    vo.area_samples = 72;
    const VplSet vpls = generate_vpls(tracer, vo);
    ASSERT_GE(vpls.vpls.size(), 10000u);
    const float clamp = 0.02f * scene.bounds().diagonal();
    const Image full = to_image(64, 64, render_full(tracer, g, vpls.vpls, ShadingOptions{clamp}, false).radiance);
    MrcsOptions o;
    const MrcsResult m = render_mrcs(tracer, g, vpls.vpls, o, clamp, false);
    EXPECT_LT(compare_images(to_image(64, 64, m.render.radiance), full).relative_rmse, 0.02);
}

TEST(Mrcs, TheViewThroughTheHolesPicksMoreRepresentativesOnTheRedPlane) {
    ThreadScope threads(0);
    const Scene scene = load_gltf(test::scene_path("holed_wall"));
    const RayTracer tracer(scene);
    VplOptions vo;
    vo.hemicube = {48};
    const VplSet vpls = generate_vpls(tracer, vo);
    int on_red[2] = {0, 0};
    for (int camera = 0; camera < 2; ++camera) {
        const ImageCamera cam(scene.cameras[camera], 320, 180);
        const GatherPoints g = make_gather_points(tracer, cam, 1, 1);
        MrcsOptions o;
        o.clustering.columns = 300;
        for (uint64_t seed : {1, 2, 3}) {
            o.seed = seed;
            for (const Representative& r : render_mrcs(tracer, g, vpls.vpls, o, 0.0f, false).representatives) {
                const uint32_t t = vpls.vpls[r.column].triangle;
                on_red[camera] += t != Vpl::kNoTriangle && scene.materials[scene.triangle_material[t]].name == "red plane";
            }
        }
    }
    EXPECT_GT(on_red[1], 2 * on_red[0]) << on_red[0] << " against " << on_red[1];
}

TEST(Npy, HeaderIsValidNumpyFormat1) {
    const std::string h = npy_header({300, 10000, 3});
    EXPECT_EQ(h.substr(0, 6), "\x93NUMPY");
    EXPECT_EQ(h.size() % 64, 0u);
    EXPECT_EQ(h.back(), '\n');
    const size_t len = static_cast<uint8_t>(h[8]) | (static_cast<uint8_t>(h[9]) << 8);
    EXPECT_EQ(len + 10, h.size());
    EXPECT_NE(h.find("'shape': (300, 10000, 3)"), std::string::npos);
    EXPECT_NE(npy_header({7}).find("(7, )"), std::string::npos);
}

}  // namespace
}  // namespace mrcs
