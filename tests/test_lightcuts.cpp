#include "mrcs/lightcuts.h"

#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image_io.h"
#include "mrcs/rng.h"
#include "mrcs/threading.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

namespace mrcs {
namespace {

// A scene, its VPLs and gather points, and their full render: the reference.
struct Case {
    Scene scene;
    std::unique_ptr<RayTracer> tracer;
    std::vector<Vpl> vpls;
    GatherPoints gather;
    float diagonal = 0.0f, clamp = 0.0f;
    FullRenderResult full;

    Case(Scene s, const VplOptions& o, int size, float clamp_fraction) : scene(std::move(s)) {
        tracer = std::make_unique<RayTracer>(scene);
        vpls = generate_vpls(*tracer, o).vpls;
        gather = make_gather_points(*tracer, ImageCamera(scene.cameras[0], size, size), 1, 1);
        diagonal = scene.bounds().diagonal();
        clamp = clamp_fraction * diagonal;
        ThreadScope threads(0);
        full = render_full(*tracer, gather, vpls, ShadingOptions{clamp}, false);
    }

    LightcutsResult lightcuts(float error, int max_cut = 1000) const {
        LightcutsOptions o;
        o.error = error;
        o.max_cut = max_cut;
        o.clamp_distance = clamp;
        return render_lightcuts(*tracer, gather, vpls, o, diagonal, false);
    }
    // Relative RMSE against the full render over the pixels that see no emitter.
    double error_of(const LightcutsResult& r) const {
        Image emission(gather.width, gather.height);
        emission.pixels = gather.emission;
        return compare_images(to_image(gather.width, gather.height, r.radiance),
                              to_image(gather.width, gather.height, full.radiance), {&emission})
            .relative_rmse;
    }
};

// The Cornell box with one bounce: a few thousand cosine VPLs.
const Case& cornell_box() {
    static const Case c = [] {
        VplOptions o;
        o.levels = 1;
        o.area_samples = 16;
        o.hemicube = {8};
        return Case(load_gltf(test::scene_path("cornell_box")), o, 32, 0.0f);
    }();
    return c;
}

// A plane, a wall standing on it and a blocker over it, lit by a point light, a spot and a sun,
// with one bounce (cosine VPLs on the plane and the wall); clamped, so the clamp is in the bounds.
const Case& punctual_and_sun() {
    static const Case c = [] {
        Scene s = test::plane(0.6f);
        const uint32_t m = s.add_material(Material{"wall", Color(0.7f, 0.5f, 0.3f), -1, Color(0.0f)});
        test::add_quad(s, {-1.5f, 0, -1}, {3, 0, 0}, {0, 2, 0}, m);        // the wall
        test::add_quad(s, {-0.5f, 0.8f, 0.2f}, {0, 0, 0.6f}, {1, 0, 0}, m);  // the blocker
        PunctualLight point, spot;
        point.position = vec3(1.0f, 1.5f, 0.5f);
        point.intensity = Color(2.0f, 1.0f, 0.5f);
        spot.type = PunctualLight::Type::Spot;
        spot.position = vec3(-1.0f, 1.8f, 1.0f);
        spot.direction = glm::normalize(vec3(0.3f, -1.0f, -0.4f));
        spot.intensity = Color(5.0f);
        spot.cos_outer = std::cos(0.6f);
        spot.cos_inner = std::cos(0.3f);
        s.punctual_lights = {point, spot};
        s.directional_lights = {DirectionalLight{glm::normalize(vec3(0.4f, -1.0f, 0.7f)), Color(1.0f, 0.9f, 0.7f)}};
        s.finalize();
        VplOptions o;
        o.levels = 1;
        o.hemicube = {8};
        o.sun_grid = 48;
        return Case(std::move(s), o, 32, 0.002f);
    }();
    return c;
}

// The office: 208 ceiling panels and 4 spots, each lighting its own corner, one bounce (40k VPLs
// with one sample per panel), clamped as by default: the scene global clusterings miss.
const Case& office() {
    static const Case c = [] {
        VplOptions o;
        o.area_samples = 1;
        return Case(load_gltf(test::scene_path("office")), o, 32, 0.02f);
    }();
    return c;
}

size_t count(const std::vector<Vpl>& vpls, Vpl::Kind kind) {
    return std::count_if(vpls.begin(), vpls.end(), [&](const Vpl& v) { return v.kind == kind; });
}

TEST(Lightcuts, TheScenesHaveEveryKindOfLight) {
    const Case& c = punctual_and_sun();
    EXPECT_EQ(count(c.vpls, Vpl::Kind::Point), 1u);
    EXPECT_EQ(count(c.vpls, Vpl::Kind::Spot), 1u);
    EXPECT_EQ(count(c.vpls, Vpl::Kind::Directional), 1u);
    EXPECT_GT(count(c.vpls, Vpl::Kind::Cosine), 500u);
    EXPECT_GT(cornell_box().vpls.size(), 1000u);
}

TEST(Lightcuts, EveryLeafIsExactlyTheFullRender) {
    for (const Case* c : {&cornell_box(), &punctual_and_sun()}) {
        ThreadScope threads(0);
        const LightcutsResult r = c->lightcuts(0.0f, static_cast<int>(c->vpls.size()));
        ASSERT_EQ(r.radiance.size(), c->full.radiance.size());
        size_t lit = 0;
        for (size_t p = 0; p < r.radiance.size(); ++p) {
            EXPECT_EQ(r.radiance[p], c->full.radiance[p]) << "pixel " << p;
            lit += c->full.radiance[p].x > 0.0;
        }
        EXPECT_GT(lit, r.radiance.size() / 2);
        // A child that keeps its parent's representative reuses its ray: one ray per light that
        // sends anything, as in the full render.
        EXPECT_EQ(r.shadow_rays, c->full.shadow_rays);
    }
}

TEST(Lightcuts, TreesHoldEveryLightOnceWithRepresentativesInside) {
    const Case& c = punctual_and_sun();
    const LightTrees trees = build_light_trees(c.vpls, c.diagonal, 1);
    EXPECT_EQ(trees[0].nodes.size(), 2 * count(c.vpls, Vpl::Kind::Cosine) - 1);
    EXPECT_EQ(trees[1].nodes.size(), 3u);
    EXPECT_EQ(trees[2].nodes.size(), 1u);
    for (const LightTree& tree : trees) {
        // Each node's lights, from the leaves up (children come after their parent).
        std::vector<std::vector<uint32_t>> lights(tree.nodes.size());
        for (size_t k = tree.nodes.size(); k-- > 0;) {
            const LightTree::Node& n = tree.nodes[k];
            if (n.leaf()) {
                lights[k] = {n.representative};
                continue;
            }
            ASSERT_GT(n.left, k);
            ASSERT_GT(n.right, k);
            lights[k] = lights[n.left];
            lights[k].insert(lights[k].end(), lights[n.right].begin(), lights[n.right].end());
            EXPECT_TRUE(n.representative == tree.nodes[n.left].representative ||
                        n.representative == tree.nodes[n.right].representative);
            EXPECT_EQ(n.first_vpl, *std::min_element(lights[k].begin(), lights[k].end()));
            for (uint32_t j : lights[k]) {
                if (tree.kind != LightTree::Kind::Omni) {
                    EXPECT_LE(std::acos(std::min(1.0f, glm::dot(c.vpls[j].normal, n.cone_axis))), n.cone_angle + 1e-3f);
                }
                if (tree.kind != LightTree::Kind::Directional) {
                    EXPECT_TRUE(glm::all(glm::lessThanEqual(n.box.lower, c.vpls[j].position)) &&
                                glm::all(glm::lessThanEqual(c.vpls[j].position, n.box.upper)));
                }
            }
        }
        if (!tree.nodes.empty()) {
            std::vector<uint32_t> all = lights[0];
            std::sort(all.begin(), all.end());
            EXPECT_EQ(std::unique(all.begin(), all.end()), all.end());
            EXPECT_EQ(all.size(), (tree.nodes.size() + 1) / 2);
        }
    }
}

// A node's bound must cover what its lights send, at any point and any normal: gather points of
// the scenes, and random points in the scene's box (inside clusters, behind them, grazing them).
TEST(Lightcuts, EveryNodesBoundCoversItsLightsUnshadowedSum) {
    Rng rng(7);
    for (const Case* c : {&cornell_box(), &punctual_and_sun()}) {
        const LightTrees trees = build_light_trees(c->vpls, c->diagonal, 3);
        const float clamp2 = c->clamp * c->clamp;
        const Bounds box = c->scene.bounds();
        for (int sample = 0; sample < 40; ++sample) {
            vec3 x, n;
            Color weight;
            if (sample % 2 == 0) {
                const uint32_t i = rng.below(static_cast<uint32_t>(c->gather.size()));
                x = c->gather.position[i], n = c->gather.shading_normal[i], weight = c->gather.weight[i];
            } else {
                x = box.lower + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * (box.upper - box.lower);
                n = glm::normalize(vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f);
                weight = Color(rng.uniform(), 0.0f, rng.uniform()) * kInvPi;
            }
            for (const LightTree& tree : trees) {
                std::vector<dvec3> sum(tree.nodes.size());
                for (size_t k = tree.nodes.size(); k-- > 0;) {
                    const LightTree::Node& node = tree.nodes[k];
                    sum[k] = node.leaf() ? dvec3(unshadowed_contribution(c->vpls[node.representative], x, n, weight, clamp2))
                                         : sum[node.left] + sum[node.right];
                    const Color bound = node_bound(tree, node, x, n, weight, clamp2);
                    for (int ch = 0; ch < 3; ++ch) ASSERT_GE(bound[ch], sum[k][ch]) << "node " << k << " channel " << ch;
                    const dvec3 lum(0.2126, 0.7152, 0.0722);
                    ASSERT_GE(glm::dot(dvec3(bound), lum), glm::dot(sum[k], lum));
                    // The estimate of a node is one of its lights carrying them all: also under the bound.
                    const Color estimate = node_unshadowed_estimate(node, c->vpls, x, n, weight, clamp2);
                    for (int ch = 0; ch < 3; ++ch) ASSERT_GE(bound[ch], estimate[ch]) << "node " << k;
                }
            }
        }
    }
}

// The root's representative is each light with probability in proportion to its luminance.
TEST(Lightcuts, RepresentativesAreDrawnInProportionToLuminance) {
    std::vector<Vpl> vpls(3);
    const float luminance[3] = {1.0f, 2.0f, 5.0f};
    for (int j = 0; j < 3; ++j) {
        vpls[j].position = vec3(static_cast<float>(j), 0, 0);
        vpls[j].flux = Color(luminance[j]);
    }
    const int seeds = 8000;
    std::map<uint32_t, int> times;
    for (int s = 0; s < seeds; ++s) ++times[build_light_trees(vpls, 10.0f, s)[0].nodes[0].representative];
    for (uint32_t j = 0; j < 3; ++j) {
        const double p = luminance[j] / 8.0;
        EXPECT_NEAR(times[j] / double(seeds), p, 4.0 * std::sqrt(p * (1 - p) / seeds)) << j;
    }
}

TEST(Lightcuts, ErrorStaysNearEpsilonAndCutsGrowAsItFalls) {
    const Case& c = cornell_box();
    ThreadScope threads(0);
    double previous_mean = 0.0;
    for (float error : {0.1f, 0.02f, 0.005f}) {
        const LightcutsResult r = c.lightcuts(error);
        const double mean = lightcuts_report(r)["cut_size"]["mean"].get<double>();
        const double rmse = c.error_of(r);
        EXPECT_LT(rmse, 2.0 * error) << "epsilon " << error;
        EXPECT_GT(mean, previous_mean) << "epsilon " << error;
        EXPECT_LT(mean, 0.5 * c.vpls.size()) << "epsilon " << error;  // a cut, not every light
        EXPECT_LT(r.shadow_rays, c.full.shadow_rays) << "epsilon " << error;
        previous_mean = mean;
    }
}

TEST(Lightcuts, OnTheOfficeTheDefaultErrorStaysNearEpsilon) {
    const Case& c = office();
    ThreadScope threads(0);
    ASSERT_GT(c.vpls.size(), 30000u);
    const LightcutsResult r = c.lightcuts(0.02f);
    EXPECT_LT(c.error_of(r), 2.0 * 0.02);
    EXPECT_LT(r.shadow_rays, c.full.shadow_rays / 20) << "a cut of a few hundred of 40k lights";
}

TEST(Lightcuts, MaxCutLimitsEveryCut) {
    const Case& c = cornell_box();
    ThreadScope threads(0);
    const LightcutsResult r = c.lightcuts(0.0f, 20);
    EXPECT_EQ(*std::max_element(r.cut_size.begin(), r.cut_size.end()), 20u);
}

TEST(Lightcuts, TheSameForOneAndTwoThreads) {
    const Case& c = punctual_and_sun();
    LightcutsResult one, two;
    {
        ThreadScope threads(1);
        one = c.lightcuts(0.02f);
    }
    {
        ThreadScope threads(2);
        two = c.lightcuts(0.02f);
    }
    EXPECT_EQ(one.radiance, two.radiance);
    EXPECT_EQ(one.cut_size, two.cut_size);
    EXPECT_EQ(one.shadow_rays, two.shadow_rays);
    EXPECT_LT(c.error_of(one), 0.04);
}

TEST(Lightcuts, ReportAndCutMap) {
    const Case& c = punctual_and_sun();
    ThreadScope threads(0);
    const LightcutsResult r = c.lightcuts(0.02f);
    const nlohmann::json report = lightcuts_report(r);
    const nlohmann::json& cut = report["cut_size"];
    EXPECT_EQ(cut["max"].get<uint32_t>(), *std::max_element(r.cut_size.begin(), r.cut_size.end()));
    ASSERT_EQ(cut["deciles"].size(), 9u);
    for (size_t d = 1; d < 9; ++d) EXPECT_LE(cut["deciles"][d - 1].get<double>(), cut["deciles"][d].get<double>());
    EXPECT_GE(cut["mean"].get<double>(), 3.0);  // at least the three roots
    EXPECT_EQ(report["nodes_per_tree"]["directional"].get<size_t>(), 1u);
    EXPECT_EQ(report["nodes_per_tree"]["omni"].get<size_t>(), 3u);

    const std::string path = testing::TempDir() + "/cut_map.png";
    write_cut_map(path, c.gather, r);
    const Image map = read_image(path);
    EXPECT_EQ(map.width, c.gather.width);
    EXPECT_GT(map.height, c.gather.height);  // the scale bar under it
    // The bar runs from the colour of 0 to that of the largest cut.
    const int bar = c.gather.height + 2;
    EXPECT_LT(max_component(map.at(0, bar)), max_component(map.at(map.width - 1, bar)));
    std::filesystem::remove(path);
}

}  // namespace
}  // namespace mrcs
