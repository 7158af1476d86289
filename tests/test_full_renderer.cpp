#include "mrcs/full_renderer.h"

#include "mrcs/gltf_loader.h"
#include "mrcs/path_tracer.h"
#include "mrcs/threading.h"

#include "test_scenes.h"

#include <gtest/gtest.h>

#include <numeric>

namespace mrcs {
namespace {

// A gather point is interpolated from its hit's barycentrics over the plane's 100-unit triangles,
// so it lies within about 1e-5 of the true hit (measured 1.3e-5 without FMA): a relative 2.5e-5
// of radiance a few units away.
constexpr double kPlaneTolerance = 5e-5;

// Radiance at the plane point under pixel (x, y) from one VPL, in closed form.
struct PlaneCase {
    Scene scene = test::plane(0.7f);
    std::unique_ptr<RayTracer> tracer = std::make_unique<RayTracer>(scene);
    ImageCamera camera{scene.cameras[0], 32, 24};
    GatherPoints gather = make_gather_points(*tracer, camera, 1, 1);

    // In double: the test's own rounding should not count against the renderer's.
    dvec3 hit(int x, int y) const {
        const dvec3 o = camera.origin(x + 0.5f, y + 0.5f), d = camera.direction(x + 0.5f, y + 0.5f);
        return o + d * (-o.y / d.y);
    }
};

TEST(FullRenderer, SingleCosineVplOverAPlaneMatchesTheClosedForm) {
    PlaneCase c;
    Vpl vpl;
    vpl.position = vec3(0.3f, 0.8f, -0.2f);
    vpl.normal = vec3(0, -1, 0);
    vpl.flux = Color(10.0f, 5.0f, 1.0f);
    const FullRenderResult r = render_full(*c.tracer, c.gather, {vpl}, ShadingOptions{}, false);
    for (auto [x, y] : {std::pair{0, 0}, {16, 12}, {31, 23}, {5, 17}, {20, 3}}) {
        const dvec3 p = c.hit(x, y);
        const dvec3 w = p - dvec3(vpl.position);
        const double d2 = glm::dot(w, w), cos = vpl.position.y / std::sqrt(d2);
        // L = rho/pi . (Phi cos / pi) . cos / d^2
        const double expected = 0.7 / kPi * (10.0 * cos / kPi) * cos / d2;
        EXPECT_NEAR(r.radiance[y * 32 + x].x, expected, kPlaneTolerance * expected) << x << "," << y;
        EXPECT_NEAR(r.radiance[y * 32 + x].y, expected / 2, kPlaneTolerance * expected);
    }
    EXPECT_EQ(r.shadow_rays, 32u * 24u);
}

TEST(FullRenderer, PointLightAndClampingMatchTheClosedForm) {
    PlaneCase c;
    Vpl vpl;
    vpl.position = vec3(-0.4f, 0.5f, 0.1f);
    vpl.kind = Vpl::Kind::Point;
    vpl.flux = Color(4.0f * kPi * 3.0f);  // I = 3 W/sr
    const float clamp = 0.9f;
    const FullRenderResult r = render_full(*c.tracer, c.gather, {vpl}, ShadingOptions{clamp}, false);
    for (auto [x, y] : {std::pair{16, 12}, {2, 2}, {30, 20}}) {
        const dvec3 p = c.hit(x, y);
        const dvec3 w = p - dvec3(vpl.position);
        const double d2 = glm::dot(w, w), cos = vpl.position.y / std::sqrt(d2);
        const double expected = 0.7 / kPi * 3.0 * cos / std::max<double>(d2, clamp * clamp);
        EXPECT_NEAR(r.radiance[y * 32 + x].x, expected, kPlaneTolerance * expected) << x << "," << y;
    }
}

// The plane (albedo 0.5) under a 1 x 1 blocker at height 1, centred over the origin.
Scene plane_under_a_blocker() {
    Scene scene = test::plane(0.5f);
    const uint32_t m = scene.add_material(Material{"blocker", Color(0.5f), -1, Color(0.0f)});
    test::add_quad(scene, {-0.5f, 1, -0.5f}, {0, 0, 1}, {1, 0, 0}, m);
    scene.finalize();
    return scene;
}

TEST(FullRenderer, OccludersCastExactShadows) {
    // A VPL at height 2 over a 1 x 1 blocker at height 1: the blocker's shadow on the plane is
    // the square |x|, |z| < 1, part of which the camera sees around the blocker.
    const Scene scene = plane_under_a_blocker();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 64, 48);
    Vpl vpl;
    vpl.position = vec3(0, 2, 0);
    vpl.normal = vec3(0, -1, 0);
    vpl.flux = Color(1.0f);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    const FullRenderResult r = render_full(tracer, g, {vpl}, ShadingOptions{}, false);
    int shadowed = 0, lit = 0;
    for (size_t i = 0; i < g.size(); ++i) {
        const vec3 p = g.position[i];
        const double value = r.radiance[g.pixel[i]].x;
        if (p.y < 0.5f && std::abs(p.x) < 0.98f && std::abs(p.z) < 0.98f) {
            EXPECT_EQ(value, 0.0) << "in the shadow at " << p.x << "," << p.z;
            ++shadowed;
        } else if (p.y > 0.5f || std::abs(p.x) > 1.02f || std::abs(p.z) > 1.02f) {
            const double d2 = glm::dot(p - vpl.position, p - vpl.position), cos = (2.0 - p.y) / std::sqrt(d2);
            EXPECT_NEAR(value, 0.5 / kPi * (cos / kPi) * cos / d2, 1e-5) << p.x << "," << p.y << "," << p.z;
            ++lit;
        }
    }
    EXPECT_GT(shadowed, 20);
    EXPECT_GT(lit, 1000);
}

// The packet set-up computes sixteen lanes at once; the MRCS rows, Lightcuts and the bias
// compensation compute one entry at a time. They must agree bit for bit, for every kind of VPL,
// and so must the rays: the lanes a packet traces are those whose scalar entry is not black, and
// each is occluded exactly when its scalar segment is.
TEST(FullRenderer, EachPacketLaneIsTheScalarEntryAndRayBitForBit) {
    const Scene scene = plane_under_a_blocker();
    const RayTracer tracer(scene);
    const GatherPoints g = make_gather_points(tracer, ImageCamera(scene.cameras[0], 40, 30), 1, 1);
    auto vpl_of = [](Vpl::Kind kind) {
        Vpl v;
        v.kind = kind;
        v.position = vec3(0.2f, 2.0f, -0.1f);
        // Oblique: the cosine lobe (nearly horizontal) and the spot cone leave part of the plane
        // unlit; the sun lights all of it.
        v.normal = glm::normalize(kind == Vpl::Kind::Cosine ? vec3(1.0f, -0.3f, 0.2f) : vec3(0.6f, -1.0f, 0.3f));
        v.flux = Color(3.0f, 2.0f, 1.0f);
        v.cos_outer = 0.9f;
        v.cos_inner = 0.95f;
        return v;
    };
    const float clamp2 = 0.3f * 0.3f;
    for (Vpl::Kind kind : {Vpl::Kind::Cosine, Vpl::Kind::Point, Vpl::Kind::Spot, Vpl::Kind::Directional}) {
        const Vpl vpl = vpl_of(kind);
        int traced = 0, black = 0, occluded = 0;
        // Packets of 16 points, and a partial one of 11, whose other lanes must stay dead.
        for (uint32_t first = 0; first < g.size(); first += 16) {
            const uint32_t lanes = first + 16 <= g.size() ? (first % 160 == 32 ? 11u : 16u) : static_cast<uint32_t>(g.size() - first);
            std::vector<uint32_t> points(lanes);
            std::iota(points.begin(), points.end(), first);
            const PacketPoints packet_points(g, points.data(), lanes);
            ShadowPacket packet(tracer.packet_width());
            PacketContributions contribution;
            const int active = build_shadow_packet(tracer, packet_points, vpl, clamp2, packet, contribution);
            tracer.occluded(packet);
            int expected_active = 0;
            for (uint32_t l = 0; l < ShadowPacket::kLanes; ++l) {
                if (l >= lanes) {
                    EXPECT_FALSE(packet.active(static_cast<int>(l)));
                    continue;
                }
                const uint32_t i = points[l];
                const Color c = unshadowed_contribution(vpl, g.position[i], g.shading_normal[i], g.weight[i], clamp2);
                for (int k = 0; k < 3; ++k) ASSERT_EQ(contribution.rgb[k][l], c[k]) << "point " << i << " kind " << int(kind);
                ASSERT_EQ(packet.active(static_cast<int>(l)), !is_black(c)) << "point " << i;
                if (is_black(c)) {
                    ++black;
                    continue;
                }
                ++expected_active;
                const RayTracer::Segment s = shadow_segment(tracer, g.position[i], g.geometric_normal[i], vpl);
                const bool blocked = tracer.occluded(s.origin, s.direction, s.tfar);
                EXPECT_EQ(packet.occluded(static_cast<int>(l)), blocked) << "point " << i;
                occluded += blocked;
            }
            EXPECT_EQ(active, expected_active);
            traced += active;
        }
        // Each kind has lit, unlit and shadowed lanes: every branch of the set-up is exercised.
        EXPECT_GT(traced, 50) << int(kind);
        if (kind != Vpl::Kind::Directional && kind != Vpl::Kind::Point) EXPECT_GT(black, 50) << int(kind);
        EXPECT_GT(occluded, 5) << int(kind);
    }
}

// Direct light from punctual lights is exact in both renderers: at pixel centres they must agree
// to float precision, spot cone and all.
TEST(FullRenderer, DirectPunctualLightEqualsThePathTracersNextEventEstimate) {
    Scene scene = test::plane(0.6f);
    PunctualLight point, spot;
    point.position = vec3(1.0f, 1.5f, 0.5f);
    point.intensity = Color(2.0f, 1.0f, 0.5f);
    spot.type = PunctualLight::Type::Spot;
    spot.position = vec3(-1.0f, 1.0f, 0.0f);
    spot.direction = glm::normalize(vec3(0.3f, -1.0f, 0.0f));
    spot.intensity = Color(5.0f);
    spot.cos_outer = std::cos(0.5f);
    spot.cos_inner = std::cos(0.3f);
    scene.punctual_lights = {point, spot};
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 40, 30);
    VplOptions o;
    o.levels = 0;
    const VplSet vpls = generate_vpls(tracer, o);
    ASSERT_EQ(vpls.vpls.size(), 2u);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    const FullRenderResult vpl = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);
    PathTracerOptions pt;
    pt.spp = 1;
    pt.max_bounces = 0;
    const PathTracerResult path = render_path_traced(tracer, camera, pt, false);
    // The point light alone gives red = 2 green; the white spot lowers that ratio inside its cone.
    int outside_cone = 0, inside_cone = 0;
    for (size_t p = 0; p < vpl.radiance.size(); ++p) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(vpl.radiance[p][c], path.radiance[p][c], 1e-6 * (1.0 + path.radiance[p][c]));
        const double ratio = vpl.radiance[p].x / vpl.radiance[p].y;
        outside_cone += std::abs(ratio - 2.0) < 1e-5;
        inside_cone += ratio < 1.9;
    }
    EXPECT_GT(outside_cone, 50);
    EXPECT_GT(inside_cone, 50);
}

// The VPL render at --levels 1 and the path tracer at --max-bounces 1 estimate the same
// transport (direct light and one diffuse bounce); unclamped, their means must agree.
TEST(FullRenderer, AgreesWithThePathTracerOnTheCornellBox) {
    ThreadScope threads(0);
    const Scene scene = load_gltf(test::scene_path("cornell_box"));
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 48, 48);
    VplOptions o;
    o.levels = 1;
    o.area_samples = 64;
    o.hemicube = {8};
    o.jitter = true;
    const VplSet vpls = generate_vpls(tracer, o);
    // Box-filtered pixels on both sides: pixel centres alone differ from them by ~2% at this size.
    const GatherPoints g = make_gather_points(tracer, camera, 4, 1);
    const FullRenderResult vpl = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);

    PathTracerOptions pt;
    pt.spp = 64;
    pt.max_bounces = 1;
    const PathTracerResult path = render_path_traced(tracer, camera, pt, false);
    // Emission seen directly is the same term in both: leave it out.
    dvec3 mean_vpl(0.0), mean_path(0.0);
    for (size_t p = 0; p < vpl.radiance.size(); ++p) {
        mean_vpl += vpl.radiance[p];
        mean_path += path.radiance[p] - dvec3(path.emission[p]);
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_GT(mean_path[c], 0.0);
        EXPECT_NEAR(mean_vpl[c] / mean_path[c], 1.0, 0.02) << "channel " << c;
    }
}

}  // namespace
}  // namespace mrcs
