// The resource guard: the VPL bound against the VPLs actually shot, and the refusals.
#include "mrcs/resource_guard.h"

#include "mrcs/environment.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

std::string refusal(double vpl_bound, const MemoryEstimate& memory, const ResourceLimits& limits) {
    try {
        check_resources(vpl_bound, memory, limits);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// In a closed box every ray lands on a surface of non-zero albedo, so the bound is the count,
// short only by the few rays that slip through the seams between walls.
TEST(ResourceGuard, VplBoundIsTightInAClosedBox) {
    Scene scene = test::closed_box(0.5f, Color(2.0f));
    PunctualLight point;
    point.position = vec3(0.1f, -0.2f, 0.3f);
    scene.punctual_lights.push_back(point);
    const RayTracer tracer(scene);
    VplOptions o;
    o.area_samples = 16;
    o.hemicube = {4, 2};
    o.levels = 2;
    // Level 0: 16 area samples and the point light; level 1: 3 x 4^2 rays per cosine VPL and
    // 6 x 4^2 for the point light; level 2: 3 x 2^2 per level-1 VPL.
    const double level1 = 16 * 48 + 96;
    EXPECT_EQ(vpl_count_bound(scene, o), 17 + level1 + level1 * 12);
    const VplSet set = generate_vpls(tracer, o);
    EXPECT_EQ(set.per_level[0], 17u);
    EXPECT_LE(static_cast<double>(set.vpls.size()), vpl_count_bound(scene, o));
    EXPECT_GE(static_cast<double>(set.vpls.size()), 0.995 * vpl_count_bound(scene, o));
}

TEST(ResourceGuard, VplBoundIsAnUpperBoundWhereRaysEscape) {
    Scene lit = test::plane(0.5f);
    PunctualLight point;
    point.position = vec3(0.0f, 1.0f, 0.0f);
    lit.punctual_lights.push_back(point);
    const RayTracer tracer(lit);
    VplOptions o;
    o.hemicube = {6};
    o.levels = 2;
    const size_t shot = generate_vpls(tracer, o).vpls.size();
    EXPECT_GT(shot, 1u);
    EXPECT_LT(static_cast<double>(shot), vpl_count_bound(lit, o));  // half the sphere misses the plane
}

// Suns and sky suns are level-0 VPLs whose bounce comes from G x G grids: counted exactly at level
// 0, bounded at level 1 (a grid's rays that miss the plane deposit nothing).
TEST(ResourceGuard, VplBoundCountsSunsAndSkySuns) {
    Scene lit = test::plane(0.5f);
    lit.directional_lights.push_back(DirectionalLight{glm::normalize(vec3(0.3f, -1.0f, 0.1f)), Color(2.0f)});
    const RayTracer tracer(lit);
    const Environment sky = Environment::constant(Color(0.5f));
    VplOptions o;
    o.env_lights = 64;
    o.sun_grid = 16;
    o.env_grid = 2;
    o.levels = 0;
    EXPECT_EQ(static_cast<double>(generate_vpls(tracer, o, &sky).vpls.size()), vpl_count_bound(lit, o, true));
    EXPECT_EQ(vpl_count_bound(lit, o, true), 1.0 + 64.0);
    EXPECT_EQ(vpl_count_bound(lit, o, false), 1.0);
    o.levels = 1;
    const size_t shot = generate_vpls(tracer, o, &sky).vpls.size();
    EXPECT_GT(shot, 65u);  // the sun's grid hits the plane
    EXPECT_LE(static_cast<double>(shot), vpl_count_bound(lit, o, true));
    EXPECT_EQ(vpl_count_bound(lit, o, true), 65.0 + 16 * 16 + 64 * 2 * 2);
}

TEST(ResourceGuard, RefusesPastTheVplLimitNamingTheBoundAndTheFlag) {
    MemoryEstimate small;
    small.add("images", 1000.0, kImageFlags);
    ResourceLimits limits;
    limits.max_vpls = 1000;
    EXPECT_EQ(refusal(1000.0, small, limits), "");
    const std::string message = refusal(1001.0, small, limits);
    EXPECT_NE(message.find("1001 VPLs"), std::string::npos) << message;
    EXPECT_NE(message.find("--max-vpls 1000"), std::string::npos) << message;
}

TEST(ResourceGuard, RefusesPastTheMemoryLimitWithTheEstimateAndTheFlagsOfItsLargestPart) {
    MemoryEstimate memory;
    memory.add("images", 2e6, kImageFlags);
    memory.add("gather points", 3e9, kGatherFlags);
    ResourceLimits limits;
    limits.max_memory = 3e9;
    const std::string message = refusal(0.0, memory, limits);
    EXPECT_NE(message.find("3.002e+09 bytes (3 GB: gather points 3 GB, images 2 MB)"), std::string::npos) << message;
    EXPECT_NE(message.find("--max-memory 3 GB"), std::string::npos) << message;
    EXPECT_NE(message.find("lower --width, --height, --spp"), std::string::npos) << message;
    limits.max_memory = 3.1e9;
    EXPECT_EQ(refusal(0.0, memory, limits), "");
}

TEST(ResourceGuard, WithoutALimitTheAvailableMemoryIsTheLimit) {
    const double available = available_memory();
    ASSERT_GT(available, 0.0);  // Linux: /proc/meminfo
    MemoryEstimate memory;
    memory.add("gather points", 2.0 * available, kGatherFlags);
    EXPECT_NE(refusal(0.0, memory, ResourceLimits{}).find("of memory available"), std::string::npos);
}

TEST(ResourceGuard, GatherMemoryGrowsWithPixelsAndSamples) {
    const double one = gather_memory(100, 100, 1, 0);
    EXPECT_GT(one, 100.0 * 100 * 52);  // at least the arrays every gather point has
    EXPECT_GT(gather_memory(100, 100, 4, 0), 3.0 * one);
    EXPECT_DOUBLE_EQ(gather_memory(200, 100, 1, 0), 2.0 * one);
    // --edge-spp is bounded as if every pixel were an edge, before the edges are found.
    EXPECT_GT(gather_memory(100, 100, 1, 16), gather_memory(100, 100, 16, 0));
}

TEST(ResourceGuard, BytesReadInDecimalUnits) {
    EXPECT_EQ(format_bytes(512), "512 bytes");
    EXPECT_EQ(format_bytes(1.5e12), "1.5 TB");
    EXPECT_EQ(format_bytes(2.5e6), "2.5 MB");
}

}  // namespace
}  // namespace mrcs
