#include "mrcs/edge_sampling.h"

#include "mrcs/gather.h"

#include "command_line.h"
#include "gltf_writer.h"
#include "test_scenes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <numeric>

namespace mrcs {
namespace {

constexpr int kSize = 16;

// A quad z(x) over x in [x0, x1], y in [-2, 2]: its corners, counter-clockwise seen from +z unless flipped.
struct Quad {
    float x0, z0, x1, z1;
    bool flipped = false;
};

// One mesh of the quads, so that only what the test varies tells them apart.
uint32_t add_mesh_of_quads(Scene& s, const std::vector<Quad>& quads, uint32_t material) {
    std::vector<vec3> p;
    std::vector<glm::uvec3> t;
    for (const Quad& q : quads) {
        const uint32_t b = static_cast<uint32_t>(p.size());
        p.insert(p.end(), {{q.x0, -2, q.z0}, {q.x1, -2, q.z1}, {q.x1, 2, q.z1}, {q.x0, 2, q.z0}});
        if (q.flipped) t.insert(t.end(), {{b, b + 2, b + 1}, {b, b + 3, b + 2}});
        else t.insert(t.end(), {{b, b + 1, b + 2}, {b, b + 2, b + 3}});
    }
    return s.add_mesh(p, t, material);
}

// An orthographic camera at z = 10 looking down -z over x, y in [-1, 1]: every depth is 10 - z.
Camera front_camera() {
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.ymag = 1.0f;
    c.camera_to_world[3] = vec4(0, 0, 10, 1);
    return c;
}

// The pixels whose centre ray and a neighbour's fall on either side of x = 0: where the test
// scenes' two halves meet, worked out from the camera alone.
std::vector<uint8_t> seam_pixels(const ImageCamera& camera) {
    const int w = camera.width(), h = camera.height();
    auto left = [&](int x, int y) { return camera.origin(x + 0.5f, y + 0.5f).x < 0.0f; };
    std::vector<uint8_t> out(static_cast<size_t>(w) * h, 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if (nx >= 0 && ny >= 0 && nx < w && ny < h && left(nx, ny) != left(x, y)) out[y * w + x] = 1;
                }
    return out;
}

// The edges the detector finds in a scene of two halves split at x = 0, built by `build`.
std::vector<uint8_t> edges_of(const std::function<void(Scene&)>& build) {
    Scene s;
    build(s);
    s.cameras.push_back(front_camera());
    s.finalize();
    const RayTracer tracer(s);
    return find_edge_pixels(tracer, ImageCamera(s.cameras[0], kSize, kSize));
}

std::vector<uint8_t> expected_seam() {
    return seam_pixels(ImageCamera(front_camera(), kSize, kSize));
}

size_t count(const std::vector<uint8_t>& mask) { return std::accumulate(mask.begin(), mask.end(), size_t(0)); }

TEST(EdgeSampling, TwoMaterialsMeetAtExactlyTheSeamPixels) {
    const auto edges = edges_of([](Scene& s) {
        const uint32_t a = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
        const uint32_t b = s.add_material(Material{"b", Color(0.5f), -1, Color(0.0f)});
        const uint32_t first = add_mesh_of_quads(s, {{-2, 0, 0, 0}, {0, 0, 2, 0}}, a);
        s.triangle_material[first + 2] = s.triangle_material[first + 3] = b;  // the right quad
    });
    ASSERT_EQ(count(expected_seam()), 2u * kSize);  // two columns
    EXPECT_EQ(edges, expected_seam());
}

TEST(EdgeSampling, TwoMeshesMeetAtExactlyTheSeamPixels) {
    const auto edges = edges_of([](Scene& s) {
        const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
        add_mesh_of_quads(s, {{-2, 0, 0, 0}}, m);
        add_mesh_of_quads(s, {{0, 0, 2, 0}}, m);
    });
    EXPECT_EQ(edges, expected_seam());
}

TEST(EdgeSampling, ADepthStepIsAnEdgePastTwoPercent) {
    auto step = [](float dz) {
        return edges_of([dz](Scene& s) {
            const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
            add_mesh_of_quads(s, {{-2, 0, 0, 0}, {0, -dz, 2, -dz}}, m);
        });
    };
    EXPECT_EQ(step(0.5f), expected_seam());  // depth 10 against 10.5: 5%
    EXPECT_EQ(count(step(0.1f)), 0u);        // 1%
}

// Seen at 80 degrees from its normal the plane's depth changes by 7% a pixel, but it is flat.
TEST(EdgeSampling, AWallAtAGrazingAngleIsNotAnEdge) {
    const auto edges = edges_of([](Scene& s) {
        const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
        const float z = 1.5f * std::tan(glm::radians(80.0f));
        add_mesh_of_quads(s, {{-1.5f, z, 1.5f, -z}}, m);
    });
    EXPECT_EQ(count(edges), 0u);
}

TEST(EdgeSampling, ACreaseIsAnEdgePast25Degrees) {
    auto crease = [](float degrees) {
        return edges_of([degrees](Scene& s) {
            const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
            const float a = glm::radians(degrees);
            // The right half folds away from the camera; its depth grows by under 2% a pixel.
            add_mesh_of_quads(s, {{-2, 0, 0, 0}, {0, 0, 2 * std::cos(a), -2 * std::sin(a)}}, m);
        });
    };
    EXPECT_EQ(crease(40.0f), expected_seam());
    EXPECT_EQ(count(crease(20.0f)), 0u);
}

TEST(EdgeSampling, AnEmitterSeenFromBehindIsAnEdge) {
    // One emissive mesh: the left half faces the camera and shows Le, the right half shows its
    // back (no emission); the normals seen are the same.
    const auto edges = edges_of([](Scene& s) {
        const uint32_t m = s.add_material(Material{"light", Color(0.5f), -1, Color(3.0f)});
        add_mesh_of_quads(s, {{-2, 0, 0, 0}, {0, 0, 2, 0, true}}, m);
    });
    EXPECT_EQ(edges, expected_seam());
}

TEST(EdgeSampling, ASilhouetteAgainstNothingIsAnEdgeAndEmptySpaceIsNot) {
    const auto edges = edges_of([](Scene& s) {
        const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
        add_mesh_of_quads(s, {{-2, 0, 0, 0}}, m);
    });
    EXPECT_EQ(edges, expected_seam());
}

// A quad ending inside the last column of pixels, right of their centres: only the centres one
// pixel outside the image see past it.
TEST(EdgeSampling, AnEdgeInsideABorderPixelShowsAgainstTheCentresOutside) {
    const auto edges = edges_of([](Scene& s) {
        const uint32_t m = s.add_material(Material{"a", Color(0.5f), -1, Color(0.0f)});
        add_mesh_of_quads(s, {{-2, 0, 1.0f - 0.4f / kSize, 0}}, m);
    });
    std::vector<uint8_t> last_column(kSize * kSize, 0);
    for (int y = 0; y < kSize; ++y) last_column[y * kSize + kSize - 1] = 1;
    EXPECT_EQ(edges, last_column);
}

TEST(EdgeSampling, OffGivesEverySpp) {
    Scene s = test::closed_box(0.5f, Color(4.0f));
    const RayTracer tracer(s);
    const PixelSampling off = make_pixel_sampling(tracer, ImageCamera(s.cameras[0], 8, 8), 3, 0);
    EXPECT_TRUE(off.edge.empty());
    EXPECT_EQ(off.edge_pixels(), 0u);
    EXPECT_EQ(off.total_samples(64), 3u * 64);
    for (uint32_t p = 0; p < 64; ++p) EXPECT_EQ(off.samples(p), 3);
}

TEST(EdgeSampling, EdgeSppBelowSppAndBelowZeroAreRefusedByName) {
    EXPECT_NO_THROW(check_pixel_sampling(4, 0));
    EXPECT_NO_THROW(check_pixel_sampling(4, 4));
    try {
        check_pixel_sampling(4, 2);
        ADD_FAILURE() << "--edge-spp 2 with --spp 4 was taken";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--edge-spp 2 is below --spp 4"), std::string::npos) << e.what();
    }
    EXPECT_THROW(check_pixel_sampling(1, -1), Error);
    EXPECT_THROW(check_pixel_sampling(0, 0), Error);
}

// The closed box from inside, wide enough to see its creases.
Scene box_with_creases() {
    Scene s = test::closed_box(0.5f, Color(4.0f));
    s.cameras[0].yfov = 1.6f;
    return s;
}

// Inside a closed box every sample finds a wall of albedo 0.5: each pixel has exactly its count of
// gather points, M at edges (the box's creases) and spp elsewhere, whose weights sum to the mean.
TEST(EdgeSampling, GatherPointWeightsOfEveryPixelSumToOne) {
    const Scene s = box_with_creases();
    const RayTracer tracer(s);
    const int size = 24, spp = 4, edge_spp = 16;
    const GatherPoints g = make_gather_points(tracer, ImageCamera(s.cameras[0], size, size), spp, 7, nullptr, edge_spp);
    const size_t pixels = static_cast<size_t>(size) * size;
    const size_t edges = g.sampling.edge_pixels();
    EXPECT_GT(edges, size_t(size));   // the creases cross the image
    EXPECT_LT(edges, pixels / 2);     // and the walls are flat
    EXPECT_EQ(g.size(), (pixels - edges) * spp + edges * edge_spp);
    EXPECT_EQ(g.sampling.total_samples(pixels), g.size());
    for (uint32_t p = 0; p < pixels; ++p) {
        ASSERT_EQ(g.pixel_count[p], static_cast<uint32_t>(g.sampling.edge[p] ? edge_spp : spp)) << p;
        double sum = 0.0;
        for (uint32_t i = g.pixel_first[p]; i < g.pixel_first[p] + g.pixel_count[p]; ++i) {
            ASSERT_EQ(g.pixel[i], p);
            sum += g.weight[i].g * kPi / 0.5;  // weight = albedo / (pi n)
        }
        EXPECT_NEAR(sum, 1.0, 1e-5) << p;
    }
}

// --edge-spp equal to --spp places the same samples as without it.
TEST(EdgeSampling, EdgeSppEqualToSppChangesNoGatherPoint) {
    const Scene s = box_with_creases();
    const RayTracer tracer(s);
    const ImageCamera camera(s.cameras[0], 16, 16);
    const GatherPoints off = make_gather_points(tracer, camera, 4, 3);
    const GatherPoints same = make_gather_points(tracer, camera, 4, 3, nullptr, 4);
    EXPECT_GT(same.sampling.edge_pixels(), 0u);
    ASSERT_EQ(off.size(), same.size());
    for (size_t i = 0; i < off.size(); ++i) {
        ASSERT_EQ(off.position[i], same.position[i]);
        ASSERT_EQ(off.weight[i], same.weight[i]);
    }
}

// The command line end to end.
std::string out_dir() { return test::out_dir("edge_sampling"); }
test::RunResult mrcs(const std::string& args) { return test::run_mrcs(args, out_dir()); }
nlohmann::json report(const std::string& path) { return nlohmann::json::parse(test::bytes(path)); }

// One large plane of one material filling the view, lit by a point light: no neighbour's depth is
// 2% away at this size, so no pixel is an edge.
TEST(EdgeSamplingCli, AnImageWithoutEdgesIsUnchanged) {
    test::GltfWriter w;
    w.mesh(test::kQuad, w.indices(test::kQuadIndices), w.material({0.6f, 0.6f, 0.6f}),
           {{"translation", {-50, -50, 0}}, {"scale", {100, 100, 1}}});
    w.camera({0, 0, 5});
    w.light({{"type", "point"}, {"intensity", 20}}, {{"translation", {0.5, 0.3, 2}}});
    const std::string scene = w.write("edge_free_plane"), dir = out_dir();
    const std::string base = "render " + scene + " --width 48 --height 40 --spp 1";
    ASSERT_EQ(mrcs(base + " -o " + dir + "/off.exr").status, 0);
    const test::RunResult r = mrcs(base + " --edge-spp 16 -o " + dir + "/on.exr");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_GT(test::bytes(dir + "/off.exr").size(), 1000u);
    EXPECT_EQ(test::bytes(dir + "/off.exr"), test::bytes(dir + "/on.exr"));
    const nlohmann::json on = report(dir + "/on.json");
    EXPECT_EQ(on["edge_pixels"], 0);
    EXPECT_EQ(on["gather_points"], 48 * 40);
    EXPECT_EQ(on["parameters"]["edge-spp"], 16);
    EXPECT_EQ(report(dir + "/off.json")["parameters"]["edge-spp"], 0);
}

// Every VPL method and the path tracer take --edge-spp, and their images change with it.
TEST(EdgeSamplingCli, EveryMethodTakesEdgeSpp) {
    const std::string dir = out_dir();
    const int w = 48, h = 40;
    const std::string base = "render " + test::scene_path("cornell_box") + " --width " + std::to_string(w) +
                             " --height " + std::to_string(h);
    const std::string vpls = " --area-samples 8 --hemicube 4 --method ";
    for (const std::string& method :
         {vpls + "full", vpls + "mrcs --rows 20 --columns 40", vpls + "random --columns 40", vpls + "lightcuts",
          vpls + "lightslice --slices 8 --columns 20 --slice-columns 40", std::string(" --method path --spp 2")}) {
        const std::string args = base + method;
        ASSERT_EQ(mrcs(args + " -o " + dir + "/off.exr").status, 0) << method;
        const test::RunResult r = mrcs(args + " --edge-spp 4 -o " + dir + "/on.exr");  // --spp 1 but for path
        ASSERT_EQ(r.status, 0) << method << ": " << r.err;
        EXPECT_NE(test::bytes(dir + "/off.exr"), test::bytes(dir + "/on.exr")) << method;
        const nlohmann::json on = report(dir + "/on.json");
        const int spp = on["parameters"]["spp"], edges = on["edge_pixels"];
        EXPECT_GT(edges, 2 * w) << method;     // the box's silhouettes and creases
        EXPECT_LT(edges, w * h / 2) << method;  // not its walls
        EXPECT_EQ(on["gather_points"], (w * h - edges) * spp + edges * 4) << method;
    }
}

// The Cornell box at 64 x 64 against the full render at --spp 64: --spp 1 --edge-spp 16 traces a
// third of --spp 16's gather points (27% of the pixels are edges) for an error measured at 1.84 x
// --spp 16's (0.0235 against 0.0128; 1.71 x before the hemicubes' orientation was drawn per VPL,
// 1.46 x before the camera moved inside the box and off its axis), and well below --spp 4's
// (0.0386).
TEST(EdgeSamplingCli, OnTheCornellBoxEdgeSpp16ComesNearSpp16AtAThirdOfItsGatherPoints) {
    const std::string dir = out_dir();
    const std::string base = "render " + test::scene_path("cornell_box") + " --width 64 --height 64 --area-samples 64 --hemicube 2";
    ASSERT_EQ(mrcs(base + " --spp 64 -o " + dir + "/reference.exr").status, 0);
    auto run = [&](const std::string& name, const std::string& flags) {
        const test::RunResult r = mrcs(base + " " + flags + " --reference " + dir + "/reference.exr -o " + dir + "/" + name + ".exr");
        EXPECT_EQ(r.status, 0) << r.err;
        return report(dir + "/" + name + ".json");
    };
    const nlohmann::json edges = run("edges", "--spp 1 --edge-spp 16"), spp16 = run("spp16", "--spp 16"),
                         spp4 = run("spp4", "--spp 4");
    const double error = edges["error"]["relative_rmse"], error16 = spp16["error"]["relative_rmse"],
                 error4 = spp4["error"]["relative_rmse"];
    EXPECT_LT(error, 2.0 * error16);
    EXPECT_LT(error, 0.7 * error4);
    const double fraction = edges["gather_points"].get<double>() / spp16["gather_points"].get<double>();
    EXPECT_GT(fraction, 0.2);
    EXPECT_LT(fraction, 0.4);
}

TEST(EdgeSamplingCli, EdgeSppBelowSppOrNegativeIsRefusedByName) {
    const std::string base = "render " + test::scene_path("cornell_box") + " --width 8 --height 8 -o " + out_dir() + "/x.exr";
    test::RunResult r = mrcs(base + " --spp 4 --edge-spp 2");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("--edge-spp 2 is below --spp 4"), std::string::npos) << r.err;
    r = mrcs(base + " --edge-spp -1");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("--edge-spp"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrcs
