// Cameras: perspective and orthographic projections, the default camera, choosing by index or name,
// look-at cameras given as text.
#include "mrcs/camera.h"

#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/overlay.h"
#include "mrcs/path_tracer.h"

#include "gltf_writer.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <functional>

namespace mrcs {
namespace {

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Camera, OrthographicRaysAreParallelFromAnImageOfTwoYmagHighAndTheAspectWide) {
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.ymag = 2.0f;
    c.camera_to_world[3] = vec4(1, 2, 3, 1);
    const ImageCamera cam(c, 40, 20);
    // The corners of the image plane: 2 ymag = 4 high, 8 wide for a 2:1 image.
    EXPECT_EQ(cam.origin(0, 0), vec3(1 - 4, 2 + 2, 3));
    EXPECT_EQ(cam.origin(40, 20), vec3(1 + 4, 2 - 2, 3));
    for (auto [x, y] : {std::pair{0.5f, 0.5f}, {13.0f, 7.5f}, {39.5f, 19.5f}}) {
        EXPECT_EQ(cam.direction(x, y), vec3(0, 0, -1));
        const std::optional<vec2> q = cam.project(cam.origin(x, y) + 7.0f * cam.direction(x, y));
        ASSERT_TRUE(q.has_value());
        EXPECT_NEAR(q->x, x, 1e-4f);
        EXPECT_NEAR(q->y, y, 1e-4f);
    }
    EXPECT_FALSE(cam.project(vec3(1, 2, 4)).has_value());  // behind the image plane
}

TEST(Camera, PerspectiveProjectionInvertsItsRays) {
    Camera c;
    c.yfov = 0.9f;
    c.camera_to_world = glm::rotate(mat4(1.0f), 0.3f, vec3(0, 1, 0));
    const ImageCamera cam(c, 32, 24);
    for (auto [x, y] : {std::pair{0.5f, 0.5f}, {20.0f, 3.25f}}) {
        EXPECT_EQ(cam.origin(x, y), vec3(0.0f));
        const std::optional<vec2> q = cam.project(5.0f * cam.direction(x, y));
        ASSERT_TRUE(q.has_value());
        EXPECT_NEAR(q->x, x, 1e-4f);
        EXPECT_NEAR(q->y, y, 1e-4f);
    }
}

// The plane seen straight down through an orthographic camera: gather points on a regular grid,
// the full render equal to the path tracer, and VPLs drawn where they lie.
TEST(Camera, OrthographicGatherPointsPathTracerAndOverlayAgree) {
    Scene scene = test::plane(0.6f);
    scene.cameras[0].projection = Camera::Projection::Orthographic;
    scene.cameras[0].ymag = 1.5f;
    PunctualLight light;
    light.position = vec3(0.4f, 1.0f, -0.3f);
    light.intensity = Color(2.0f);
    scene.punctual_lights = {light};
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 32, 24);
    const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
    ASSERT_EQ(g.size(), 32u * 24u);
    for (size_t i = 0; i < g.size(); ++i) {
        const int x = static_cast<int>(g.pixel[i] % 32), y = static_cast<int>(g.pixel[i] / 32);
        // Camera x is world x, camera y is world -z; the plane is 3 below the camera.
        EXPECT_NEAR(g.position[i].x, (2.0f * (x + 0.5f) / 32 - 1) * 1.5f * 32 / 24, 1e-5f);
        EXPECT_NEAR(g.position[i].z, -(1 - 2.0f * (y + 0.5f) / 24) * 1.5f, 1e-5f);
        EXPECT_NEAR(g.depth[g.pixel[i]], 3.0f, 1e-5f);
    }
    VplOptions o;
    o.levels = 0;
    const VplSet vpls = generate_vpls(tracer, o);
    const FullRenderResult full = render_full(tracer, g, vpls.vpls, ShadingOptions{}, false);
    PathTracerOptions pt;
    pt.spp = 1;  // pixel centres, as the gather points
    pt.max_bounces = 0;
    const PathTracerResult path = render_path_traced(tracer, camera, pt, false);
    for (size_t p = 0; p < full.radiance.size(); ++p)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(full.radiance[p][c], path.radiance[p][c], 1e-6 * (1.0 + path.radiance[p][c]));
    EXPECT_GT(full.radiance[0].x, 0.0);

    // A VPL on the plane under pixel (5, 7) is drawn there (a 3 x 3 dot in level 0's colour).
    Vpl vpl;
    vpl.position = camera.origin(5.5f, 7.5f) + 3.0f * camera.direction(5.5f, 7.5f);
    const std::vector<uint8_t> rgb = draw_vpl_overlay(Image(32, 24), 0.0f, camera, {vpl});
    const glm::u8vec3 yellow = level_colour(0);
    for (auto [x, y] : {std::pair{5, 7}, {4, 6}, {6, 8}})
        for (int c = 0; c < 3; ++c) EXPECT_EQ(rgb[3 * (y * 32 + x) + c], yellow[c]) << x << "," << y;
    EXPECT_EQ(rgb[3 * (7 * 32 + 8)], 0);
}

TEST(Camera, ASceneWithoutCameraIsFramedAsGltfViewersDo) {
    test::GltfWriter w;
    w.mesh({-1, 0, 2, 3, 0, 2, 3, 2, 0, -1, 2, 0}, w.indices(test::kQuadIndices), w.material({0.5f, 0.5f, 0.5f}, {1, 1, 1}));
    std::vector<std::string> warnings;
    const Scene s = load_gltf(w.write("no_camera"), &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("no camera: using a default camera framing the scene"), std::string::npos) << warnings[0];
    ASSERT_EQ(s.cameras.size(), 1u);
    const Camera& c = s.cameras[0];
    EXPECT_EQ(c.projection, Camera::Projection::Perspective);
    EXPECT_FLOAT_EQ(c.yfov, 0.8f);
    // Box [-1,3] x [0,2] x [0,2]: centre (1,1,1), bounding sphere radius sqrt(6); looking along -Z.
    const float distance = std::sqrt(6.0f) / std::sin(0.4f);
    EXPECT_NEAR(c.camera_to_world[3].x, 1.0f, 1e-5f);
    EXPECT_NEAR(c.camera_to_world[3].y, 1.0f, 1e-5f);
    EXPECT_NEAR(c.camera_to_world[3].z, 1.0f + distance, 1e-4f);
    EXPECT_EQ(glm::mat3(c.camera_to_world), glm::mat3(1.0f));
    // The bounding sphere touches the top and bottom of the image: every vertex is inside it.
    const ImageCamera cam(c, 64, 64);
    for (const vec3& p : s.positions) {
        const std::optional<vec2> q = cam.project(p);
        ASSERT_TRUE(q.has_value());
        EXPECT_TRUE(q->x > 0 && q->x < 64 && q->y > 0 && q->y < 64) << q->x << "," << q->y;
    }
    // Where the top edge of the view crosses the centre's depth: r / cos(yfov / 2) above the centre.
    EXPECT_NEAR(cam.project(vec3(1, 1 + std::sqrt(6.0f) / std::cos(0.4f), 1))->y, 0.0f, 1e-4f);
}

// Camera nodes in node order, named by the node (else the camera); the second one orthographic
// while the first is used.
TEST(Camera, CamerasAreTheSceneCameraNodesChosenByIndexOrName) {
    test::GltfWriter w = test::lit_quad();  // node 2: an unnamed perspective camera at (0, 0, 5)
    w.doc["cameras"][0]["name"] = "lens";
    w.doc["cameras"].push_back({{"type", "orthographic"}, {"name", "plan"},
                                {"orthographic", {{"xmag", 3}, {"ymag", 2}, {"znear", 0}, {"zfar", 10}}}});
    w.add_node({{"camera", 1}, {"name", "top view"}, {"translation", {0, 4, 0}}});
    w.add_node({{"camera", 0}, {"translation", {0, 0, 9}}});  // camera 0 used twice
    const std::string path = w.write("cameras");
    const Scene s = load_gltf(path);
    ASSERT_EQ(s.cameras.size(), 3u);
    EXPECT_EQ(s.cameras[0].name, "lens");
    EXPECT_EQ(s.cameras[1].name, "top view");
    EXPECT_EQ(s.cameras[1].projection, Camera::Projection::Orthographic);
    EXPECT_FLOAT_EQ(s.cameras[1].ymag, 2.0f);
    EXPECT_EQ(s.cameras[2].camera_to_world[3].z, 9.0f);

    EXPECT_EQ(&select_camera(s, "1", path), &s.cameras[1]);
    EXPECT_EQ(&select_camera(s, "top view", path), &s.cameras[1]);
    EXPECT_EQ(&select_camera(s, "lens", path), &s.cameras[0]);
    EXPECT_EQ(error_of([&] { select_camera(s, "plan", path); }),
              path + ": --camera 'plan': no camera of that name (cameras: 0 'lens', 1 'top view', 2 'lens')");
    EXPECT_EQ(error_of([&] { select_camera(s, "3", path); }),
              path + ": --camera 3 out of range (cameras: 0 'lens', 1 'top view', 2 'lens')");
    EXPECT_EQ(error_of([&] { select_camera(Scene{}, "0", path); }), path + ": the scene has no camera");

    w.doc["cameras"][1]["orthographic"]["ymag"] = 0;
    EXPECT_NE(error_of([&] { load_gltf(w.write("bad_ortho")); }).find("camera 1 has an ymag that is not a positive number"),
              std::string::npos);
}

TEST(Camera, ALookAtLooksFromEyeAtTargetWithUpUpAndItsFovInDegrees) {
    const std::optional<Camera> axis = parse_look_at("eye=1,2,3;target=1,2,-5;fov=90");
    ASSERT_TRUE(axis);
    EXPECT_EQ(axis->camera_to_world, glm::translate(mat4(1.0f), vec3(1, 2, 3)));  // looking along -Z, +Y up
    EXPECT_FLOAT_EQ(axis->yfov, 0.5f * kPi);
    EXPECT_FLOAT_EQ(parse_look_at("target=0,0,0; eye=0,0,1")->yfov, 45.0f * kPi / 180.0f) << "fov defaults to 45";

    // Any pose: the target at the image centre, up towards the top, the fov spanning the height.
    const vec3 eye(2, 3, -1), target(-1, 0.5f, 4), up(0, 0, 1);
    const Camera c = *parse_look_at("eye=2,3,-1;target=-1,0.5,4;up=0,0,1;fov=30");
    const ImageCamera cam(c, 40, 20);
    const vec3 forward = glm::normalize(target - eye);
    EXPECT_LT(glm::length(cam.direction(20, 10) - forward), 1e-6f);
    const std::optional<vec2> centre = cam.project(target);
    ASSERT_TRUE(centre);
    EXPECT_LT(glm::length(*centre - vec2(20, 10)), 1e-4f);
    const vec3 top = cam.direction(20, 0);
    EXPECT_NEAR(glm::degrees(std::acos(glm::dot(top, forward))), 15.0f, 1e-3f);
    EXPECT_GT(glm::dot(top, up), glm::dot(forward, up)) << "the image's top leans towards up";
    EXPECT_FALSE(parse_look_at("0")) << "an index is no look-at";
    EXPECT_FALSE(parse_look_at("front view")) << "a name is no look-at";
}

TEST(Camera, AMalformedLookAtIsRefusedInOneLineSayingWhatIsWrong) {
    const std::pair<const char*, const char*> cases[] = {
        {"eye=0,0,1", "eye=X,Y,Z and target=X,Y,Z are both needed"},
        {"eye=0,0;target=0,0,0", "eye '0,0' is not three numbers X,Y,Z"},
        {"eye=0,0,x;target=0,0,0", "eye '0,0,x' is not three numbers X,Y,Z"},
        {"eye=0,0,nan;target=0,0,0", "eye '0,0,nan' is not three numbers X,Y,Z"},
        {"eye=0,0,1e39;target=0,0,0", "eye '0,0,1e39' is not three numbers X,Y,Z"},
        {"eye=0,0,1;target=0,0,1", "eye and target are the same point"},
        {"eye=0,0,1;target=0,0,0;up=0,0,2", "up is zero or along the view direction"},
        {"eye=0,0,1;target=0,0,0;up=0,0,0", "up is zero or along the view direction"},
        {"eye=0,0,1;target=0,0,0;fov=180", "fov '180' is not a number of degrees in (0, 180)"},
        {"eye=0,0,1;target=0,0,0;fov=", "fov '' is not a number of degrees in (0, 180)"},
        {"eye=0,0,1;target=0,0,0;eye=1,1,1", "eye given twice"},
        {"eye=0,0,1;target=0,0,0;zoom=2", "unknown field 'zoom' (eye, target, up, fov)"},
    };
    for (const auto& [text, what] : cases) {
        EXPECT_EQ(error_of([&] { parse_look_at(text); }), "--camera '" + std::string(text) + "': " + what);
        std::string value = text;
        EXPECT_EQ(camera_check().check(value), "'" + std::string(text) + "': " + what);
    }
    for (std::string fine : {"0", "front", "eye=0,0,1;target=0,0,0"}) EXPECT_EQ(camera_check().check(fine), "");
}

// The Cornell box's camera sees nothing past the box: the rays through every pixel's corners (so
// through any sample of any pixel) hit the box's walls at 128 and 256 pixels, and every pixel's
// gather point has a depth (the 1-spp image has no black rim).
TEST(Camera, TheCornellBoxCameraSeesOnlyTheBox) {
    const Scene scene = load_gltf(test::scene_path("cornell_box"));
    const RayTracer tracer(scene);
    for (int size : {128, 256}) {
        const ImageCamera camera(scene.cameras[0], size, size);
        int missed = 0;
        for (int y = 0; y <= size; ++y)
            for (int x = 0; x <= size; ++x)
                missed += !tracer.intersect(camera.origin(x, y), camera.direction(x, y)).valid;
        EXPECT_EQ(missed, 0) << size << " px";
        const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
        EXPECT_EQ(std::count(g.depth.begin(), g.depth.end(), 0.0f), 0) << size << " px";
    }
}

}  // namespace
}  // namespace mrcs
