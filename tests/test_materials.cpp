// --materials: the lambert reading renders what mrcs rendered before glTF materials.
#include "command_line.h"
#include "test_scenes.h"

#include "mrcs/environment.h"
#include "mrcs/image_io.h"
#include "mrcs/path_tracer.h"

#include <cstring>

using namespace mrcs;

namespace {

// FNV-1a over the bytes of the image's floats.
uint64_t pixel_hash(const Image& image) {
    uint64_t h = 1469598103934665603ull;
    for (const Color& c : image.pixels) {
        unsigned char b[sizeof(Color)];
        std::memcpy(b, &c, sizeof(Color));
        for (unsigned char x : b) h = (h ^ x) * 1099511628211ull;
    }
    return h;
}

uint64_t render_hash(const std::string& args) {
    const std::string dir = test::out_dir("Materials");
    const test::RunResult r = test::run_mrcs("render " + test::scene_path("cornell_box") + " --width 20 --height 20 --materials lambert " + args +
                                                 " -o " + dir + "/out.exr --threads 2",
                                             dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return pixel_hash(read_image(dir + "/out.exr"));
}

}  // namespace

// The hashes were computed before glTF materials, on branch passes at 3b6a255 (main 0da5e4e with the
// hemicube's orientation drawn per source), with the same commands less --materials lambert (the
// path tracer through its Lambertian code path, untouched).
TEST(Materials, LambertRendersTheBytesItRenderedBefore) {
    const std::string kernels = test::pinned_kernels();
    if (kernels.empty()) GTEST_SKIP() << "the pins are of Embree's AVX2 and SSE4.2 kernels";
    const bool avx2 = kernels == "avx2";
    EXPECT_EQ(render_hash("--method full --area-samples 16 --hemicube 4"),
              avx2 ? 6987708509563921907ull : 4453913379230044431ull);
    EXPECT_EQ(render_hash("--method path --spp 4 --max-bounces 2"), avx2 ? 2222000928573190255ull : 1649585689352642279ull);
}

// A sun on a glossy plane, seen through a pinhole: the path tracer's direct light alone (no emitter,
// no sky, so its BRDF-sampled rays find nothing) is, at every pixel, E cos(theta) f(wo, wi) with wo
// towards the camera, and not the Lambertian E cos(theta) rho / pi.
TEST(Materials, SunOnAGlossyPlaneIsECosF) {
    Scene scene = test::plane(0.7f);
    scene.materials[0].base_color = Color(0.9f, 0.6f, 0.3f);
    scene.materials[0].metallic = 0.4f;
    scene.materials[0].roughness = 0.3f;
    scene.material_model = MaterialModel::Gltf;
    DirectionalLight sun;
    sun.direction = glm::normalize(vec3(0.4f, -1.0f, 0.2f));
    sun.irradiance = Color(3.0f, 2.0f, 1.0f);
    scene.directional_lights = {sun};
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 40, 30);
    PathTracerOptions options;
    options.spp = 1;
    options.max_bounces = 0;
    const PathTracerResult path = render_path_traced(tracer, camera, options, false);
    Brdf brdf;
    brdf.base_color = scene.materials[0].base_color;
    brdf.metallic = 0.4f;
    brdf.roughness = 0.3f;
    const vec3 n(0.0f, 1.0f, 0.0f), wi = -sun.direction;
    double lambert_gap = 0.0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const vec3 wo = -camera.direction(x + 0.5f, y + 0.5f);
            const dvec3 expected = dvec3(sun.irradiance * glm::dot(n, wi) * brdf.eval(n, wo, wi));
            const dvec3 got = path.radiance[static_cast<size_t>(y) * camera.width() + x];
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], expected[c], 1e-4 * expected[c]) << x << " " << y << " " << c;
            lambert_gap = glm::max(lambert_gap, std::abs(got.x - double(sun.irradiance.x * glm::dot(n, wi) * brdf.base_color.x * kInvPi)));
        }
    EXPECT_GT(lambert_gap, 0.05);  // the specular highlight: not the Lambertian value
}

// A glossy plane under a constant sky L: its direct light is L times the BRDF's directional albedo at
// every pixel. The path tracer reaches the sky both by the sky's sampling and by the BRDF's rays; the
// power heuristic's weights must sum to one (double counting would give up to 2 L albedo).
TEST(Materials, GlossyPlaneUnderAConstantSkyIsLTimesAlbedo) {
    Scene scene = test::plane(0.7f);
    scene.materials[0].base_color = Color(0.9f, 0.6f, 0.3f);
    scene.materials[0].metallic = 0.6f;
    scene.materials[0].roughness = 0.35f;
    scene.material_model = MaterialModel::Gltf;
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 8, 6);
    const Environment sky = Environment::constant(Color(2.0f));
    PathTracerOptions options;
    options.spp = 4096;
    options.max_bounces = 0;
    options.sky = &sky;
    const PathTracerResult path = render_path_traced(tracer, camera, options, false);
    Brdf brdf;
    brdf.base_color = scene.materials[0].base_color;
    brdf.metallic = 0.6f;
    brdf.roughness = 0.35f;
    const vec3 n(0.0f, 1.0f, 0.0f);
    double ratio = 0.0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const dvec3 expected = 2.0 * dvec3(brdf.albedo(n, -camera.direction(x + 0.5f, y + 0.5f)));
            const dvec3 got = path.radiance[static_cast<size_t>(y) * camera.width() + x];
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 0.05 * expected[c]) << x << " " << y << " " << c;
            ratio += got.x / expected.x;
        }
    EXPECT_NEAR(ratio / (camera.width() * camera.height()), 1.0, 0.01);
}

// A glossy plane lit by a square area light out of the camera's view: the path tracer's direct
// light (light samples and BRDF rays that hit the light, weighed by the power heuristic) converges
// at every pixel to the integral over the light of Le f cos_x cos_y / d^2, by a midpoint rule.
TEST(Materials, GlossyPlaneUnderAnAreaLightMatchesTheIntegralOverTheLight) {
    Scene scene = test::plane(0.7f);
    scene.materials[0].base_color = Color(0.8f, 0.7f, 0.6f);
    scene.materials[0].metallic = 0.5f;
    scene.materials[0].roughness = 0.3f;
    const uint32_t light = scene.add_material(Material{"light", Color(0.0f), -1, Color(6.0f)});
    const vec3 corner(2.0f, 1.0f, -0.5f), eu(1.0f, 0.0f, 0.0f), ev(0.0f, 0.0f, 1.0f);  // faces down
    test::add_quad(scene, corner, eu, ev, light);
    scene.material_model = MaterialModel::Gltf;
    scene.finalize();
    const RayTracer tracer(scene);
    const ImageCamera camera(scene.cameras[0], 8, 6);
    PathTracerOptions options;
    options.spp = 4096;
    options.max_bounces = 0;
    const PathTracerResult path = render_path_traced(tracer, camera, options, false);
    Brdf brdf;
    brdf.base_color = scene.materials[0].base_color;
    brdf.metallic = 0.5f;
    brdf.roughness = 0.3f;
    const vec3 n(0.0f, 1.0f, 0.0f);
    double ratio = 0.0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            // The pixel's box filter (its paths are jittered over it) by 6 x 6 points, the light by 60 x 60.
            constexpr int kSub = 6, kGrid = 60;
            double expected = 0.0;
            for (int a = 0; a < kSub; ++a)
                for (int c = 0; c < kSub; ++c) {
                    const float px = x + (a + 0.5f) / kSub, py = y + (c + 0.5f) / kSub;
                    const vec3 o = camera.origin(px, py), d = camera.direction(px, py);
                    const vec3 p = o + d * (-o.y / d.y);
                    for (int i = 0; i < kGrid; ++i)
                        for (int j = 0; j < kGrid; ++j) {
                            const vec3 q = corner + eu * ((i + 0.5f) / kGrid) + ev * ((j + 0.5f) / kGrid);
                            const vec3 w = q - p;
                            const float d2 = glm::dot(w, w);
                            const vec3 wi = w / std::sqrt(d2);
                            expected += 6.0 * brdf.eval(n, -d, wi).x * wi.y * wi.y / d2;  // cos_x = cos_y = wi.y
                        }
                }
            expected /= double(kGrid) * kGrid * kSub * kSub;  // dA: the light's area is 1
            const double got = path.radiance[static_cast<size_t>(y) * camera.width() + x].x;
            EXPECT_NEAR(got, expected, 0.05 * expected) << x << " " << y;
            ratio += got / expected;
        }
    EXPECT_NEAR(ratio / (camera.width() * camera.height()), 1.0, 0.01);
}
