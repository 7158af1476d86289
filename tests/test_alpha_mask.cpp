// alphaMode MASK: a cut-out texel is empty space for every ray. A checkerboard cut out of a
// textured quad must light, shadow and look exactly like the same checkerboard made of geometry.
#include "mrcs/compare.h"
#include "mrcs/full_renderer.h"
#include "mrcs/gltf_loader.h"
#include "mrcs/path_tracer.h"
#include "mrcs/threading.h"

#include "gltf_writer.h"

#include <gtest/gtest.h>

namespace mrcs {
namespace {

constexpr int kCells = 4;           // the blocker: kCells x kCells cells over [-1,1]^2 at y = 1
constexpr float kFloorAlbedo = 0.5f, kBlockerAlbedo = 0.8f;
constexpr int kWidth = 64, kHeight = 48;

bool opaque_cell(int i, int j) { return (i + j) % 2 == 0; }

// A quad in the plane y, over [x0,x1] x [z0,z1], wound so that its front faces down.
std::vector<float> horizontal_quad(float x0, float z0, float x1, float z1, float y) {
    return {x0, y, z0, x1, y, z0, x1, y, z1, x0, y, z1};
}

enum class Blocker { Geometry, AlphaMask };

// A floor and a back wall, the checkerboard blocker above the floor and a light above that: a point
// light, or a small emissive quad facing down. A tilted camera sees the floor around and through
// the blocker, and the foot of the wall, which bounces light onto both.
std::string checkerboard_scene(Blocker blocker, bool area_light) {
    test::GltfWriter w;
    const int quad = w.indices(test::kQuadIndices);
    const int floor = w.material({kFloorAlbedo, kFloorAlbedo, kFloorAlbedo});
    w.mesh(horizontal_quad(-4, -4, 4, 4, 0), quad, floor);
    w.mesh({-4, 0, -2.5f, 4, 0, -2.5f, 4, 3, -2.5f, -4, 3, -2.5f}, quad, floor);
    const int white = w.material({kBlockerAlbedo, kBlockerAlbedo, kBlockerAlbedo});
    const float cell = 2.0f / kCells;
    if (blocker == Blocker::Geometry) {
        for (int j = 0; j < kCells; ++j)
            for (int i = 0; i < kCells; ++i)
                if (opaque_cell(i, j))
                    w.mesh(horizontal_quad(-1 + i * cell, -1 + j * cell, -1 + (i + 1) * cell, -1 + (j + 1) * cell, 1), quad, white);
    } else {
        // Texel (i, j) is cell (i, j): u runs along x, v along z. The texture's RGB is white, so
        // the albedo is the factor's, as for the geometry.
        std::vector<uint8_t> rgba;
        for (int j = 0; j < kCells; ++j)
            for (int i = 0; i < kCells; ++i) rgba.insert(rgba.end(), {255, 255, 255, uint8_t(opaque_cell(i, j) ? 255 : 0)});
        const int texture = w.texture_rgba(kCells, kCells, rgba);
        w.doc["materials"][white]["alphaMode"] = "MASK";
        w.doc["materials"][white]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", texture}};
        const int node = w.mesh(horizontal_quad(-1, -1, 1, 1, 1), quad, white);
        w.attribute(w.doc["nodes"][node]["mesh"], "TEXCOORD_0", w.floats({0, 0, 1, 0, 1, 1, 0, 1}, "VEC2", 2));
    }
    if (area_light)
        w.mesh(horizontal_quad(0.05f, -0.05f, 0.55f, 0.45f, 3), quad, w.material({0, 0, 0}, {1, 1, 1}, 20.0f));
    else
        w.light({{"type", "point"}, {"intensity", 20}}, {{"translation", {0.3, 3, 0.2}}});
    // At (0, 4, 3) looking down at (0, 0.5, 0): turned about x by atan2(-3.5, 3).
    const double half = 0.5 * std::atan2(-3.5, 3.0);
    w.camera({0, 4, 3}, {{"rotation", {std::sin(half), 0, 0, std::cos(half)}}});
    return w.write(std::string("checkerboard_") + (blocker == Blocker::Geometry ? "geometry" : "mask") +
                   (area_light ? "_area" : "_point"));
}

struct Render {
    Scene scene;
    std::unique_ptr<RayTracer> tracer;
    std::unique_ptr<ImageCamera> camera;
    GatherPoints gather;

    Render(Blocker blocker, bool area_light) : scene(load_gltf(checkerboard_scene(blocker, area_light))) {
        tracer = std::make_unique<RayTracer>(scene);
        camera = std::make_unique<ImageCamera>(scene.cameras[0], kWidth, kHeight);
        gather = make_gather_points(*tracer, *camera, 1, 1);
    }
    Image vpl_image(int levels) const {
        VplOptions o;
        o.levels = levels;
        o.area_samples = 16;
        o.hemicube = {8};
        const VplSet vpls = generate_vpls(*tracer, o);
        return to_image(kWidth, kHeight, render_full(*tracer, gather, vpls.vpls, ShadingOptions{}, false).radiance,
                        &gather.emission);
    }
    Image path_image() const {
        PathTracerOptions o;
        o.spp = 4;
        o.max_bounces = 1;
        return to_image(kWidth, kHeight, render_path_traced(*tracer, *camera, o, false).radiance);
    }
};

TEST(AlphaMask, CameraRaysSeeTheFloorThroughTheHoles) {
    const Render mask(Blocker::AlphaMask, false);
    EXPECT_EQ(mask.scene.triangles.size(), 6u);  // floor, wall and blocker: one quad each
    int through_holes = 0, on_cells = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            // Where the pixel's ray crosses the blocker's plane, well inside a cell.
            const vec3 o = mask.camera->origin(x + 0.5f, y + 0.5f), d = mask.camera->direction(x + 0.5f, y + 0.5f);
            const vec3 p = o + d * ((1.0f - o.y) / d.y);
            const vec2 c = (vec2(p.x, p.z) + 1.0f) * 0.5f * static_cast<float>(kCells);
            const vec2 in_cell = c - glm::floor(c);
            if (glm::any(glm::lessThan(c, vec2(0.0f))) || glm::any(glm::greaterThanEqual(c, vec2(kCells))) ||
                glm::any(glm::lessThan(in_cell, vec2(0.1f))) || glm::any(glm::greaterThan(in_cell, vec2(0.9f))))
                continue;
            const bool opaque = opaque_cell(static_cast<int>(c.x), static_cast<int>(c.y));
            const size_t pixel = static_cast<size_t>(y) * kWidth + x;
            EXPECT_NEAR(mask.gather.albedo[pixel].x, opaque ? kBlockerAlbedo : kFloorAlbedo, 1e-6f) << x << "," << y;
            (opaque ? on_cells : through_holes) += 1;
        }
    EXPECT_GT(through_holes, 100);
    EXPECT_GT(on_cells, 100);

    // Every primary hit is the geometry checkerboard's, but at cell edges.
    const Render geometry(Blocker::Geometry, false);
    int differ = 0;
    for (size_t p = 0; p < mask.gather.depth.size(); ++p) differ += std::abs(mask.gather.depth[p] - geometry.gather.depth[p]) > 1e-4f;
    EXPECT_LT(differ, kWidth * kHeight / 100);
}

TEST(AlphaMask, CastsTheShadowOfTheSameCheckerboardMadeOfGeometry) {
    ThreadScope threads(0);
    for (bool area_light : {false, true}) {
        const Render mask(Blocker::AlphaMask, area_light), geometry(Blocker::Geometry, area_light);
        // Direct light only (shadow rays), then with one bounce (VPL shooting rays too): the same
        // to float precision.
        for (int levels : {0, 1}) {
            const ErrorMetrics e = compare_images(mask.vpl_image(levels), geometry.vpl_image(levels));
            EXPECT_LT(e.relative_rmse, 1e-5) << "area light " << area_light << ", levels " << levels;
        }
    }
    // The direct light of the point light: fully lit and fully shadowed floor both present.
    const Image direct = Render(Blocker::AlphaMask, false).vpl_image(0);
    int dark = 0;
    for (const Color& c : direct.pixels) dark += c.r == 0.0f;
    EXPECT_GT(dark, 200);
    EXPECT_LT(dark, kWidth * kHeight - 1000);
}

TEST(AlphaMask, PathTracerSeesAndIsShadowedThroughTheSameHoles) {
    ThreadScope threads(0);
    const Render mask(Blocker::AlphaMask, true), geometry(Blocker::Geometry, true);
    // The same pixel samples and random numbers meet the same surfaces: the same paths.
    const ErrorMetrics e = compare_images(mask.path_image(), geometry.path_image());
    EXPECT_LT(e.relative_rmse, 1e-5);
}

}  // namespace
}  // namespace mrcs
