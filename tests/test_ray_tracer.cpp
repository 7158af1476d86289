// Packets at every width and every ISA the CPU runs (docs/DESIGN.md section 11): each lane holds a
// valid ray, the image does not depend on the width, no ray slips through an edge, and ISAs agree.
#include "mrcs/camera.h"
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/image.h"
#include "mrcs/rng.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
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

// Watertight: in a closed box (twelve triangles) no ray from inside escapes, at any ISA the
// environment forces (scripts/test.sh runs this under each). The camera's rays through every pixel
// at 256 x 256 (the image's diagonals run along the box's edges, where the rays slipped through on
// SSE4.2 without Embree's robust mode) and, from points inside, rays aimed exactly at points of the
// triangles' edges (the walls' and each quad's diagonal): every one hits a wall, as a closest hit,
// as one occlusion ray, in packets and in a stream.
TEST(RayTracer, NoRayFromInsideAClosedBoxEscapes) {
    const Scene scene = test::closed_box(0.5f, Color(1.0f));
    const RayTracer tracer(scene, EmbreeOptions::from_environment());
    const float inf = std::numeric_limits<float>::infinity();
    struct Ray {
        vec3 origin, direction;
    };
    std::vector<Ray> rays;
    const ImageCamera camera(scene.cameras[0], 256, 256);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x)
            rays.push_back({camera.origin(x + 0.5f, y + 0.5f), camera.direction(x + 0.5f, y + 0.5f)});
    Rng rng(11);
    for (int k = 0; k < 20000; ++k) {
        const vec3 o(rng.uniform() * 1.8f - 0.9f, rng.uniform() * 1.8f - 0.9f, rng.uniform() * 1.8f - 0.9f);
        const uint32_t t = std::min(static_cast<uint32_t>(rng.uniform() * 12.0f), 11u);  // the walls', not the light's
        const int e = k % 3;
        const vec3 a = scene.positions[scene.triangles[t][e]], b = scene.positions[scene.triangles[t][(e + 1) % 3]];
        rays.push_back({o, glm::mix(a, b, rng.uniform()) - o});
    }
    std::vector<ShadowRay> stream;
    ShadowPacket packet(tracer.packet_width());
    int escaped = 0, escaped_packed = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const Ray& r = rays[i];
        const Hit hit = tracer.intersect(r.origin, r.direction);
        const bool inside = hit.valid && glm::all(glm::lessThan(glm::abs(r.origin + hit.t * r.direction), vec3(1.001f)));
        escaped += !inside || !tracer.occluded(r.origin, r.direction, inf);
        EXPECT_TRUE(inside) << "ray " << i << " from " << r.origin.x << " " << r.origin.y << " " << r.origin.z;
        stream.push_back(make_shadow_ray(r.origin, r.direction, inf));
        const int lane = static_cast<int>(i % ShadowPacket::kLanes);
        packet.set(lane, r.origin, r.direction, inf);
        if (lane == ShadowPacket::kLanes - 1) {
            tracer.occluded(packet);
            for (int l = 0; l < ShadowPacket::kLanes; ++l) escaped_packed += !packet.occluded(l);
        }
    }
    tracer.occluded_stream(stream.data(), stream.size());
    int escaped_streamed = 0;
    for (const ShadowRay& r : stream) escaped_streamed += !r.occluded();
    EXPECT_EQ(escaped, 0) << tracer.embree().config;
    EXPECT_EQ(escaped_packed, 0) << tracer.embree().config;
    EXPECT_EQ(escaped_streamed, 0) << tracer.embree().config;
}

// The Cornell box at a small size, with few VPLs, for comparing tracers.
struct CornellCase {
    Scene scene = load_gltf(test::scene_path("cornell_box"));

    struct Render {
        GatherPoints gather;
        Image image;
    };
    Render render(const EmbreeOptions& embree, int size = 40) const {
        const RayTracer tracer(scene, embree);
        VplOptions o;
        o.area_samples = 16;
        const VplSet vpls = generate_vpls(tracer, o);
        ImageCamera camera(scene.cameras[0], size, size);
        Render r{make_gather_points(tracer, camera, 1, 1), Image()};
        const float clamp = 0.02f * scene.bounds().diagonal();
        r.image = to_image(size, size, render_full(tracer, r.gather, vpls.vpls, ShadingOptions{clamp}, false).radiance);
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

// DESIGN section 11: across ISAs the full render agrees to relative RMSE 1e-4 over the whole
// image (emitters left out), at the 96 x 96: rays do not slip between triangles (the robust
// scene), a point on a crease is not shadowed by the other wall (kShadowRayStart), and no pixel
// centre lies exactly on a crease of the Cornell box (its camera is off the box's axis).
TEST(RayTracer, FullRendersAgreeAcrossIsas) {
    const CornellCase c;
    const CornellCase::Render best = c.render(EmbreeOptions{}, 96);
    const Image emission(96, 96, best.gather.emission);
    int compared = 0;
    for (const char* config : {"isa=sse2", "isa=sse4.2", "isa=avx", "isa=avx2", "isa=avx512"}) {
        if (!runs_here(config)) continue;
        ++compared;
        const CornellCase::Render r = c.render(EmbreeOptions{config, 0}, 96);
        const ErrorMetrics m = compare_images(r.image, best.image, {&emission});
        EXPECT_GT(m.pixels_compared, 9000u) << config;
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
