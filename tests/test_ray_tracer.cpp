// Packets at every width and every ISA the CPU runs (docs/DESIGN.md section 11): each lane holds a
// valid ray, the image does not depend on the width, and ISAs agree but where a camera ray meets
// a triangle edge.
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image.h"
#include "mrcs/rng.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

#include <cstring>
#include <new>

namespace mrcs {
namespace {

const int kWidths[] = {4, 8, 16};

// The environment's device (test.sh forces each ISA through it) at a given packet width.
EmbreeOptions at_width(int width) {
    EmbreeOptions o = EmbreeOptions::from_environment();
    o.packet_width = width;
    return o;
}

// Whether Embree can make a device for this config on this CPU.
bool runs_here(const std::string& config) {
    try {
        probe_embree(EmbreeOptions{config, 0});
        return true;
    } catch (const Error&) {
        return false;
    }
}

TEST(RayTracer, EveryActiveLaneOfAPacketMatchesItsSingleRayAtEveryWidth) {
    const Scene scene = test::closed_box(0.5f, Color(1.0f));
    for (int width : kWidths) {
        const RayTracer tracer(scene, at_width(width));
        ASSERT_EQ(tracer.packet_width(), width);
        // A packet over memory holding what a stack may: nothing but set and kill may
        // decide what Embree sees.
        alignas(ShadowPacket) unsigned char storage[sizeof(ShadowPacket)];
        std::memset(storage, 0x7e, sizeof storage);  // 8.4e37 in every field: tnear <= tfar, yet no valid ray
        ShadowPacket& packet = *new (storage) ShadowPacket(width);
        Rng rng(7);
        struct Ray {
            vec3 origin, direction;
            float tfar;
        };
        Ray rays[ShadowPacket::kLanes];
        int occluded = 0, active = 0;
        // Other lanes active in each round: what an inactive lane held must not reach Embree,
        // which traces every lane of a packet wider than the native one (and Debian's Embree
        // asserts that each is a valid ray).
        for (int round = 0; round < 200; ++round) {
            const int every = 1 + (round + 3) % 7, offset = round % 3;
            for (int l = 0; l < ShadowPacket::kLanes; ++l) {
                if ((l + offset) % every != 0) {
                    packet.kill(l);
                    continue;
                }
                // From inside the box to a point above the light's quad at y = 0.9: some blocked.
                const vec3 o(rng.uniform() * 1.8f - 0.9f, rng.uniform() * 1.6f - 0.9f, rng.uniform() * 1.8f - 0.9f);
                const vec3 t(rng.uniform() * 0.6f - 0.3f, 0.95f, rng.uniform() * 0.6f - 0.3f);
                rays[l] = {o, glm::normalize(t - o), glm::length(t - o)};
                packet.set(l, rays[l].origin, rays[l].direction, rays[l].tfar);
            }
            tracer.occluded(packet);
            for (int l = 0; l < ShadowPacket::kLanes; ++l) {
                if (!packet.active(l)) continue;
                ++active;
                occluded += packet.occluded(l);
                EXPECT_EQ(packet.occluded(l), tracer.occluded(rays[l].origin, rays[l].direction, rays[l].tfar))
                    << "width " << width << ", round " << round << ", lane " << l;
            }
        }
        EXPECT_GT(occluded, active / 10) << "the test's rays should often be blocked by the light's quad";
        EXPECT_LT(occluded, active - active / 10);
    }
}

// The Cornell box at a small size, with few VPLs, for comparing tracers.
struct CornellCase {
    Scene scene = load_gltf(test::scene_path("cornell_box"));

    struct Render {
        GatherPoints gather;
        Image image;
    };
    Render render(const EmbreeOptions& embree) const {
        const RayTracer tracer(scene, embree);
        VplOptions o;
        o.area_samples = 16;
        const VplSet vpls = generate_vpls(tracer, o);
        ImageCamera camera(scene.cameras[0], 40, 40);
        Render r{make_gather_points(tracer, camera, 1, 1), Image()};
        const float clamp = 0.02f * scene.bounds().diagonal();
        r.image = to_image(40, 40, render_full(tracer, r.gather, vpls.vpls, ShadingOptions{clamp}, false).radiance);
        return r;
    }
};

TEST(RayTracer, TheFullRenderIsTheSameAtEveryPacketWidth) {
    const CornellCase c;
    const Image native = c.render(at_width(0)).image;
    for (int width : kWidths) {
        const Image image = c.render(at_width(width)).image;
        ASSERT_EQ(image.pixels.size(), native.pixels.size());
        for (size_t p = 0; p < image.pixels.size(); ++p)
            ASSERT_EQ(image.pixels[p], native.pixels[p]) << "width " << width << ", pixel " << p;
    }
}

// Whether pixel p of a 40x40 render lies on a crease: a neighbour (of 8) sees a normal more than
// 25 degrees away.
bool on_a_crease(const GatherPoints& g, int p) {
    const int x = p % 40, y = p / 40;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= 40 || ny >= 40) continue;
            if (glm::dot(g.normal[p], g.normal[ny * 40 + nx]) < 0.9f) return true;
        }
    return false;
}

// Across ISAs Embree's floating point differs (FMA, BVH width), so a camera ray through a pixel
// centre on an edge may hit the other side of it (another wall, the floor behind a box), and one
// that meets a corner may land a hair beyond it, where the other wall shadows every VPL: those
// pixels differ whole. Everywhere else the images agree to relative RMSE 1e-4.
TEST(RayTracer, IsasAgreeAwayFromCreasesAndSilhouettes) {
    const CornellCase c;
    const CornellCase::Render best = c.render(EmbreeOptions{});
    int compared = 0;
    for (const char* config : {"isa=sse2", "isa=sse4.2", "isa=avx", "isa=avx2", "isa=avx512"}) {
        if (!runs_here(config)) continue;
        ++compared;
        const CornellCase::Render r = c.render(EmbreeOptions{config, 0});
        Image left_out(40, 40);
        int moved = 0;
        for (int p = 0; p < 40 * 40; ++p) {
            const bool other_surface = r.gather.albedo[p] != best.gather.albedo[p] ||
                                       glm::dot(r.gather.normal[p], best.gather.normal[p]) < 0.99f ||
                                       std::abs(r.gather.depth[p] - best.gather.depth[p]) > 1e-3f * best.gather.depth[p];
            moved += other_surface;
            if (other_surface || on_a_crease(best.gather, p)) left_out.pixels[p] = Color(1.0f);
        }
        EXPECT_LE(moved, 16) << config << ": at most 1% of the camera rays may move to another surface";
        const ErrorMetrics m = compare_images(r.image, best.image, &left_out);
        EXPECT_GT(m.pixels_compared, 1000u) << config;
        EXPECT_LT(m.relative_rmse, 1e-4) << config;
    }
    EXPECT_GE(compared, 2) << "every x86-64 CPU runs at least SSE2 and SSE4.2";
}

TEST(RayTracer, AnIsaTheCpuLacksIsAClearError) {
    if (__builtin_cpu_supports("avx512f")) GTEST_SKIP() << "this CPU runs AVX-512";
    try {
        probe_embree(EmbreeOptions{"isa=avx512", 0});
        FAIL() << "an AVX-512 device on a CPU without it";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "embree: cannot create a device with MRCS_EMBREE_CONFIG=\"isa=avx512\": the CPU does not support "
                     "that ISA");
    }
}

TEST(RayTracer, ThePacketWidthIsFourEightOrSixteen) {
    EXPECT_THROW(probe_embree(EmbreeOptions{"", 2}), Error);
    EXPECT_EQ(probe_embree(EmbreeOptions{"", 16}).packet_width, 16);
    const EmbreeInfo sse = probe_embree(EmbreeOptions{"isa=sse4.2", 0});
    EXPECT_EQ(sse.native_width, 4);
    EXPECT_EQ(sse.packet_width, 4);
    EXPECT_EQ(sse.config, "isa=sse4.2");
}

TEST(RayTracer, TheEnvironmentChoosesTheConfigAndWidth) {
    const char* config = std::getenv("MRCS_EMBREE_CONFIG");
    const std::string saved = config ? config : "";
    setenv("MRCS_EMBREE_CONFIG", "isa=sse4.2", 1);
    setenv("MRCS_PACKET_WIDTH", "8", 1);
    const EmbreeOptions o = EmbreeOptions::from_environment();
    EXPECT_EQ(o.config, "isa=sse4.2");
    EXPECT_EQ(o.packet_width, 8);
    setenv("MRCS_PACKET_WIDTH", "32", 1);
    EXPECT_THROW(EmbreeOptions::from_environment(), Error);
    unsetenv("MRCS_PACKET_WIDTH");
    EXPECT_EQ(EmbreeOptions::from_environment().packet_width, 0);
    if (config) setenv("MRCS_EMBREE_CONFIG", saved.c_str(), 1);
    else unsetenv("MRCS_EMBREE_CONFIG");
}

}  // namespace
}  // namespace mrcs
