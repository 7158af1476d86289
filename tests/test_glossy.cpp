// Glossy surfaces at gather points and VPLs (docs/DESIGN.md, materials): --materials lambert renders
// the bytes it rendered before, and the exact limits and closed forms hold with the glTF BRDF.
#include "mrcs/bias_compensation.h"
#include "mrcs/image_io.h"
#include "mrcs/lightcuts.h"
#include "mrcs/lightslice.h"
#include "mrcs/mrcs.h"
#include "mrcs/rng.h"
#include "mrcs/threading.h"

#include "command_line.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <cstring>

namespace mrcs {
namespace {

std::string out_dir() { return test::out_dir("glossy"); }

// FNV-1a over the image's floats: its bytes, without the EXR's metadata (which lists the flags).
uint64_t pixel_hash(const std::string& exr) {
    const Image image = read_image(exr);
    uint64_t h = 1469598103934665603ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(image.pixels.data());
    for (size_t i = 0; i < image.pixels.size() * sizeof(Color); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
    return h;
}

// The image hashes before glossy materials, every surface Lambertian: of branch passes at 3b6a255
// (main 0da5e4e with the hemicube's orientation drawn per source, section 17), the same commands
// less --materials lambert.
TEST(Glossy, LambertMaterialsRenderTodaysBytes) {
    const std::string d = out_dir(), cornell = test::scene_path("cornell_box"), sunroom = test::scene_path("sunroom");
    const std::string small = " --width 24 --height 20 --area-samples 8 --threads 2 ";
    const std::string lambert = " --materials lambert";
    struct Case {
        std::string args;
        uint64_t avx2, sse42;
    };
    const Case cases[] = {
        {cornell + small + "--method full", 7933398383727117172uLL, 11988328337125074604uLL},
        {cornell + small + "--method full --vpl-emission diffuse", 7933398383727117172uLL, 11988328337125074604uLL},
        {cornell + small + "--method full --levels 2 --bias-compensation --clamp-distance 0.1", 4339739882968544267uLL,
         17183671619197647089uLL},
        {cornell + small + "--method mrcs --rows 12 --columns 30", 18221614489204730267uLL, 3467340928829946037uLL},
        {cornell + small + "--method random --columns 30", 7317556944304091645uLL, 15931033393966162759uLL},
        {cornell + small + "--method lightcuts", 6335849724462614305uLL, 1258082111771216178uLL},
        {cornell + small + "--method lightslice --slices 8 --columns 30 --slice-columns 40", 4489267348860057828uLL,
         1750482994898961535uLL},
        {sunroom + small + "--method full --sun-grid 16", 1915458103090921371uLL, 3969378546312755854uLL},
        {sunroom + small + "--method lightcuts --sun-grid 16 --vpl-sampling random", 13076063581330273282uLL,
         2971052398804777304uLL},
    };
    const std::string kernels = test::pinned_kernels();
    if (kernels.empty()) GTEST_SKIP() << "the pins are of Embree's AVX2 and SSE4.2 kernels";
    int k = 0;
    for (const Case& c : cases) {
        const std::string exr = d + "/" + std::to_string(k++) + ".exr";
        ASSERT_EQ(test::run_mrcs("render " + c.args + lambert + " -o " + exr, d).status, 0) << c.args;
        EXPECT_EQ(pixel_hash(exr), kernels == "avx2" ? c.avx2 : c.sse42) << c.args;
    }
}

// A glTF material of the given factors.
Material glossy(const std::string& name, Color base, float metallic, float roughness, Color emission = Color(0.0f)) {
    Material m{name, base, -1, emission};
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
}

// A closed box like test::closed_box, every surface glossy: a rough gold floor, a shiny dielectric
// back wall, a half-metal left wall, rough dielectrics elsewhere; an area light under the ceiling.
Scene glossy_box() {
    Scene s;
    const uint32_t rough = s.add_material(glossy("rough", Color(0.7f), 0.0f, 0.8f));
    const uint32_t gold = s.add_material(glossy("gold", Color(1.0f, 0.78f, 0.34f), 1.0f, 0.35f));
    const uint32_t shiny = s.add_material(glossy("shiny", Color(0.2f, 0.3f, 0.6f), 0.0f, 0.25f));
    const uint32_t half = s.add_material(glossy("half", Color(0.8f, 0.3f, 0.2f), 0.5f, 0.5f));
    const uint32_t light = s.add_material(glossy("light", Color(0.5f), 0.0f, 1.0f, Color(8.0f)));
    const float a = 1.0f;
    using test::add_quad;
    add_quad(s, {-a, -a, -a}, {0, 0, 2 * a}, {2 * a, 0, 0}, gold);    // floor
    add_quad(s, {-a, a, -a}, {2 * a, 0, 0}, {0, 0, 2 * a}, rough);    // ceiling
    add_quad(s, {-a, -a, -a}, {2 * a, 0, 0}, {0, 2 * a, 0}, shiny);   // back
    add_quad(s, {-a, -a, a}, {0, 2 * a, 0}, {2 * a, 0, 0}, rough);    // front
    add_quad(s, {-a, -a, -a}, {0, 2 * a, 0}, {0, 0, 2 * a}, half);    // left
    add_quad(s, {a, -a, -a}, {0, 0, 2 * a}, {0, 2 * a, 0}, rough);    // right
    add_quad(s, {-0.2f, 0.9f, -0.2f}, {0.4f, 0, 0}, {0, 0, 0.4f}, light);
    Camera c;
    c.camera_to_world = mat4(1.0f);
    c.camera_to_world[3] = vec4(0, 0, 0.9f, 1);
    s.cameras.push_back(c);
    s.material_model = MaterialModel::Gltf;
    s.finalize();
    return s;
}

// The glossy box's VPLs (two levels, glossy VPLs) and gather points, and their full render.
struct GlossyCase {
    ThreadScope threads{0};
    Scene scene;
    RayTracer tracer{scene};
    GatherPoints gather;
    VplSet vpls;
    float clamp, diagonal;
    std::vector<dvec3> full;

    explicit GlossyCase(Scene s, int size = 16) : scene(std::move(s)) {
        gather = make_gather_points(tracer, ImageCamera(scene.cameras[0], size, size), 1, 1);
        VplOptions o;
        o.levels = 2;
        o.area_samples = 8;
        o.hemicube = {6, 2};
        vpls = generate_vpls(tracer, o);
        diagonal = scene.bounds().diagonal();
        clamp = 0.05f * diagonal;
        full = render_full(tracer, gather, vpls.vpls, ShadingOptions{clamp}, false).radiance;
    }
};

const GlossyCase& box_case() {
    static const GlossyCase c(glossy_box());
    return c;
}

TEST(Glossy, TheBoxHasGlossyGatherPointsAndVplsAndLight) {
    const GlossyCase& c = box_case();
    size_t glossy_points = 0, glossy_vpls = 0;
    for (size_t i = 0; i < c.gather.size(); ++i) glossy_points += c.gather.glossy(i) != nullptr;
    for (const Vpl& v : c.vpls.vpls) glossy_vpls += v.kind == Vpl::Kind::Glossy;
    EXPECT_EQ(glossy_points, c.gather.size());
    EXPECT_GT(glossy_vpls, 1000u);
    dvec3 total(0.0);
    for (const dvec3& p : c.full) total += p;
    EXPECT_GT(total.x, 1.0);
}

TEST(Glossy, LightcutsAtErrorZeroIsTheFullRender) {
    const GlossyCase& c = box_case();
    LightcutsOptions o;
    o.error = 0.0f;
    o.max_cut = 1 << 30;
    o.clamp_distance = c.clamp;
    const LightcutsResult r = render_lightcuts(c.tracer, c.gather, c.vpls.vpls, o, c.diagonal, false);
    ASSERT_EQ(r.radiance.size(), c.full.size());
    for (size_t p = 0; p < c.full.size(); ++p) ASSERT_EQ(r.radiance[p], c.full[p]) << "pixel " << p;
}

// The GGX material bound and glossy lights' emission bound: every node's bound covers the
// unshadowed sum of its lights and its estimate, at the box's glossy gather points and at random
// points, normals, view directions and materials (from mirror-like to rough, dielectric to metal).
TEST(Glossy, EveryLightcutsBoundCoversItsLightsAtGlossyPoints) {
    const GlossyCase& c = box_case();
    const LightTrees trees = build_light_trees(c.vpls.vpls, c.diagonal, 3);
    const float clamp2 = c.clamp * c.clamp;
    const Bounds box = c.scene.bounds();
    Rng rng(11);
    for (int sample = 0; sample < 60; ++sample) {
        vec3 x, n, wo;
        Brdf brdf;
        Color weight(1.0f);
        if (sample % 2 == 0) {
            const uint32_t i = rng.below(static_cast<uint32_t>(c.gather.size()));
            x = c.gather.position[i], n = c.gather.shading_normal[i], wo = c.gather.outgoing[i];
            brdf = c.gather.brdf[i];
        } else {
            x = box.lower + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * (box.upper - box.lower);
            n = glm::normalize(vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f);
            wo = glm::normalize(vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f);
            if (glm::dot(wo, n) < 0.0f) wo = -wo;
            brdf = Brdf{Color(rng.uniform(), rng.uniform(), rng.uniform()), rng.uniform() < 0.5f ? 0.0f : rng.uniform(),
                        0.03f + rng.uniform(), false};
        }
        for (const LightTree& tree : trees) {
            std::vector<dvec3> sum(tree.nodes.size());
            for (size_t k = tree.nodes.size(); k-- > 0;) {
                const LightTree::Node& node = tree.nodes[k];
                sum[k] = node.leaf() ? dvec3(unshadowed_contribution(c.vpls.vpls[node.representative], x, n, weight,
                                                                     clamp2, &brdf, wo))
                                     : sum[node.left] + sum[node.right];
                const Color bound = node_bound(tree, node, x, n, weight, clamp2, &brdf, wo);
                for (int ch = 0; ch < 3; ++ch) ASSERT_GE(bound[ch], sum[k][ch]) << "node " << k << " channel " << ch;
                const Color estimate = node_unshadowed_estimate(node, c.vpls.vpls, x, n, weight, clamp2, &brdf, wo);
                for (int ch = 0; ch < 3; ++ch) ASSERT_GE(bound[ch], estimate[ch]) << "node " << k;
            }
        }
    }
}

TEST(Glossy, MrcsWithOneClusterPerVplIsTheFullRender) {
    const GlossyCase& c = box_case();
    MrcsOptions o;
    o.rows.rows = 16;
    o.rows.estimator = RowEstimator::Block;
    o.rows.block_samples = 0;
    o.clustering.columns = static_cast<int>(c.vpls.vpls.size());
    const MrcsResult m = render_mrcs(c.tracer, c.gather, c.vpls.vpls, o, c.clamp, false);
    for (const Representative& r : m.representatives) ASSERT_EQ(r.scale, 1.0);
    ASSERT_EQ(m.render.radiance.size(), c.full.size());
    for (size_t p = 0; p < c.full.size(); ++p) ASSERT_EQ(m.render.radiance[p], c.full[p]) << "pixel " << p;
}

TEST(Glossy, LightSliceWithOneClusterPerVplIsTheFullRender) {
    const GlossyCase& c = box_case();
    const int n = static_cast<int>(c.vpls.vpls.size());
    LightSliceOptions o;
    o.slices = 6;
    o.neighbours = 2;
    o.clustering.columns = n;
    o.slice_columns = n;
    o.estimator = RowEstimator::Block;
    o.block_samples = 0;
    const LightSliceResult ls = render_lightslice(c.tracer, c.gather, c.vpls.vpls, o, c.clamp, c.diagonal, false);
    for (const auto& reps : ls.representatives)
        for (const Representative& rep : reps) ASSERT_EQ(rep.scale, 1.0);
    EXPECT_EQ(ls.render.radiance, c.full);
}

// A sun of irradiance E on a glossy plane: every pixel is E cos(theta_i) f(w_o, w_i), w_o towards the
// camera through the pixel's centre.
TEST(Glossy, ASunOnAGlossyPlaneIsTheClosedFormAtEveryPixel) {
    for (const Material& m : {glossy("metal", Color(0.9f, 0.6f, 0.3f), 1.0f, 0.3f), glossy("plastic", Color(0.2f, 0.5f, 0.3f), 0.0f, 0.15f)}) {
        Scene s;
        test::add_quad(s, {-50, 0, 50}, {100, 0, 0}, {0, 0, -100}, s.add_material(m));
        Camera cam;
        // Looks down and along -z at 45 degrees from 3 above the plane: the sun's highlight in view.
        const vec3 eye(0, 3, 3), forward = glm::normalize(vec3(0, -1, -1)), up = glm::normalize(vec3(0, 1, -1));
        cam.camera_to_world = mat4(vec4(glm::cross(forward, up), 0), vec4(up, 0), vec4(-forward, 0), vec4(eye, 1));
        cam.yfov = 1.0f;
        s.cameras.push_back(cam);
        DirectionalLight sun;
        sun.direction = glm::normalize(vec3(0, -1, 0.8f));
        sun.irradiance = Color(3.0f, 2.0f, 1.0f);
        s.directional_lights.push_back(sun);
        s.material_model = MaterialModel::Gltf;
        s.finalize();
        const RayTracer tracer(s);
        const ImageCamera camera(s.cameras[0], 32, 24);
        const GatherPoints g = make_gather_points(tracer, camera, 1, 1);
        VplOptions o;
        o.levels = 0;
        const FullRenderResult r = render_full(tracer, g, generate_vpls(tracer, o).vpls, ShadingOptions{}, false);
        const Brdf brdf{m.base_color, m.metallic, m.roughness, false};
        const vec3 n(0, 1, 0), wi = -sun.direction;
        double peak = 0.0;
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 32; ++x) {
                const vec3 wo = -camera.direction(x + 0.5f, y + 0.5f);
                const Color expected = sun.irradiance * glm::dot(n, wi) * brdf.eval(n, wo, wi);
                const dvec3& got = r.radiance[static_cast<size_t>(y) * 32 + x];
                for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(got[ch], expected[ch], 1e-5 * expected[ch] + 1e-7) << x << "," << y;
                peak = std::max(peak, got.x);
            }
        EXPECT_GT(peak, 3.0 * r.radiance[0].x);  // a highlight, not a Lambertian plane
    }
}

// A glossy VPL's hemicube sends f cos of its arriving flux: what the next level receives is, summed,
// its flux times its directional albedo (to the hemicube's resolution); with --vpl-emission
// diffuse the same surface point becomes a cosine VPL of exactly that flux.
TEST(Glossy, VplsEmitTheirBrdfOrTheirAlbedoDiffusely) {
    ThreadScope threads(0);
    const Scene scene = glossy_box();
    const RayTracer tracer(scene);
    VplOptions o;
    o.levels = 2;
    o.area_samples = 2;
    o.hemicube = {4, 24};
    const VplSet brdf = generate_vpls(tracer, o);
    o.emission = VplEmission::Diffuse;
    const VplSet diffuse = generate_vpls(tracer, o);
    ASSERT_EQ(brdf.per_level[1], diffuse.per_level[1]);
    const size_t first = brdf.per_level[0], second = first + brdf.per_level[1];
    dvec3 sent(0.0), received(0.0);
    for (size_t j = first; j < second; ++j) {
        const Vpl& v = brdf.vpls[j];
        ASSERT_EQ(v.kind, Vpl::Kind::Glossy);
        const Color albedo = v.brdf.albedo(v.normal, v.incident);
        sent += dvec3(v.flux * albedo);
        const Vpl& d = diffuse.vpls[j];
        ASSERT_EQ(d.kind, Vpl::Kind::Cosine);
        ASSERT_EQ(d.position, v.position);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(d.flux[c], v.flux[c] * albedo[c], 1e-5f * d.flux[c]);
    }
    for (size_t j = second; j < brdf.vpls.size(); ++j) received += dvec3(brdf.vpls[j].flux);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(received[c], sent[c], 0.03 * sent[c]) << c;
    for (const Vpl& d : diffuse.vpls) ASSERT_NE(d.kind, Vpl::Kind::Glossy);
}

}  // namespace
}  // namespace mrcs

namespace mrcs {
namespace {

// Direct light of a point light at surface point (x, its BRDF, seen from wo), with its shadow ray.
Color direct_from(const RayTracer& tracer, const PunctualLight& light, const SurfaceHit& s, const vec3& wo) {
    const RayTracer::Segment seg = RayTracer::segment_to(s.position, s.geometric_normal, light.position, tracer.epsilon());
    if (tracer.occluded(seg.origin, seg.direction, seg.tfar)) return Color(0.0f);
    const vec3 to = light.position - s.position;
    const float d2 = glm::dot(to, to);
    const vec3 wi = to / std::sqrt(d2);
    return s.brdf.eval(s.shading_normal, wo, wi) * light.intensity * (glm::max(0.0f, glm::dot(s.shading_normal, wi)) / d2);
}

// One bounce of glossy light: the full render of jittered VPL sets (--vpl-emission brdf, no clamp),
// averaged over seeds, converges to the path tracer's estimate (direct light plus one bounce
// drawn from each gather point's BRDF), computed here independently; diffuse emission does not.
TEST(Glossy, TheFullRenderOfGlossyVplsConvergesToThePathTracersOneBounce) {
    ThreadScope threads(0);
    Scene s;
    const uint32_t gold = s.add_material(glossy("gold", Color(1.0f, 0.78f, 0.34f), 1.0f, 0.3f));
    const uint32_t shiny = s.add_material(glossy("shiny", Color(0.3f, 0.5f, 0.2f), 0.0f, 0.25f));
    test::add_quad(s, {-2, 0, 2}, {4, 0, 0}, {0, 0, -3}, gold);  // floor y = 0, z in [-1, 2]
    test::add_quad(s, {-2, 0, -1}, {4, 0, 0}, {0, 3, 0}, shiny);  // back wall z = -1
    PunctualLight light;
    light.position = vec3(0.6f, 1.2f, 0.8f);
    light.intensity = Color(4.0f);
    s.punctual_lights.push_back(light);
    Camera cam;
    const vec3 eye(0, 1.0f, 2.5f), forward = glm::normalize(vec3(0, 0.4f, -0.4f) - eye);
    const vec3 right = glm::normalize(glm::cross(forward, vec3(0, 1, 0))), up = glm::cross(right, forward);
    cam.camera_to_world = mat4(vec4(right, 0), vec4(up, 0), vec4(-forward, 0), vec4(eye, 1));
    cam.yfov = 0.6f;
    s.cameras.push_back(cam);
    s.material_model = MaterialModel::Gltf;
    s.finalize();
    const RayTracer tracer(s);
    const int size = 8;
    const GatherPoints g = make_gather_points(tracer, ImageCamera(s.cameras[0], size, size), 1, 1);
    ASSERT_EQ(g.size(), static_cast<size_t>(size * size));

    // The path tracer's: at each gather point, direct light and M bounces drawn from its BRDF (per
    // pixel, as the renders are).
    std::vector<dvec3> path(g.size(), dvec3(0.0)), bounce(g.size(), dvec3(0.0));
    const int paths = 8192;
    for (uint32_t i = 0; i < g.size(); ++i) {
        SurfaceHit x;
        x.position = g.position[i];
        x.shading_normal = g.shading_normal[i];
        x.geometric_normal = g.geometric_normal[i];
        x.brdf = g.brdf[i];
        const uint32_t p = g.pixel[i];
        path[p] = dvec3(direct_from(tracer, light, x, g.outgoing[i]));
        Rng rng(hash_key(77, i));
        for (int k = 0; k < paths; ++k) {
            const float u1 = rng.uniform(), u2 = rng.uniform(), lobe = rng.uniform();
            const auto b = x.brdf.sample(x.shading_normal, g.outgoing[i], vec2(u1, u2), lobe);
            if (!b) continue;
            const Hit hit = tracer.intersect(tracer.offset_origin(x.position, x.geometric_normal, b->wi), b->wi);
            if (!hit.valid) continue;
            const SurfaceHit y = s.surface_at(hit.triangle, hit.u, hit.v, b->wi);
            bounce[p] += dvec3(b->weight * direct_from(tracer, light, y, -b->wi)) / static_cast<double>(paths);
        }
        path[p] += bounce[p];
    }
    // The VPLs': K jittered sets, averaged.
    // Clamped at `clamp` (0: not), and with bias compensation added if `compensate`.
    auto vpl_mean = [&](VplEmission emission, int sets, float clamp = 0.0f, bool compensate = false) {
        std::vector<dvec3> mean(g.size(), dvec3(0.0));
        for (int k = 0; k < sets; ++k) {
            VplOptions o;
            o.levels = 1;
            o.hemicube = {32};
            o.jitter = true;
            o.emission = emission;
            o.seed = 100 + k;
            const std::vector<Vpl> vpls = generate_vpls(tracer, o).vpls;
            std::vector<dvec3> r = render_full(tracer, g, vpls, ShadingOptions{clamp}, false).radiance;
            if (compensate) {
                const CompensationResult c = compensate_bias(tracer, s, g, vpls, {clamp, 1, o.seed}, false);
                const std::vector<dvec3> added = sum_per_pixel(g, c.value);
                for (size_t p = 0; p < r.size(); ++p) r[p] += added[p];
            }
            for (size_t p = 0; p < mean.size(); ++p) mean[p] += r[p] / static_cast<double>(sets);
        }
        return mean;
    };
    auto relative_rmse = [&](const std::vector<dvec3>& test) {
        double num = 0.0, den = 0.0;
        for (size_t p = 0; p < path.size(); ++p) {
            const dvec3 d = test[p] - path[p];
            num += glm::dot(d, d);
            den += glm::dot(path[p], path[p]);
        }
        return std::sqrt(num / den);
    };
    double bounce_share = 0.0, total = 0.0;
    for (size_t p = 0; p < path.size(); ++p) bounce_share += glm::dot(bounce[p], dvec3(1.0)), total += glm::dot(path[p], dvec3(1.0));
    const double brdf_8 = relative_rmse(vpl_mean(VplEmission::Brdf, 8)), brdf_32 = relative_rmse(vpl_mean(VplEmission::Brdf, 32));
    const double diffuse_32 = relative_rmse(vpl_mean(VplEmission::Diffuse, 32));
    std::printf("one bounce %.3f of the light; relative RMSE against the path tracer: brdf %.4f (8 sets), %.4f (32), "
                "diffuse %.4f (32)\n", bounce_share / total, brdf_8, brdf_32, diffuse_32);
    EXPECT_GT(bounce_share / total, 0.3);
    // Noise that falls with the sets (fitted over sets and paths: no bias left to a tenth of it),
    // where the diffuse approximation keeps its bias.
    EXPECT_LT(brdf_32, 0.05);
    EXPECT_LT(brdf_32, 0.85 * brdf_8);
    EXPECT_GT(diffuse_32, 2.5 * brdf_32);
    // Clamped at a fifth of the scene's size the render falls short; bias compensation, drawing
    // from and evaluating the glossy BRDFs, adds it back.
    const float clamp = 0.2f * s.bounds().diagonal();
    // Its one gather ray per point is noisy per pixel: compared on the image's total.
    auto total_ratio = [&](const std::vector<dvec3>& test) {
        dvec3 a(0.0), b(0.0);
        for (size_t p = 0; p < path.size(); ++p) a += test[p], b += path[p];
        return glm::dot(a, dvec3(1.0)) / glm::dot(b, dvec3(1.0));
    };
    const double clamped = total_ratio(vpl_mean(VplEmission::Brdf, 8, clamp));
    const double compensated = total_ratio(vpl_mean(VplEmission::Brdf, 64, clamp, true));
    std::printf("clamped %.4f, compensated %.4f of the path tracer's total\n", clamped, compensated);
    EXPECT_LT(clamped, 0.9);
    EXPECT_NEAR(compensated, 1.0, 0.03);
}

}  // namespace
}  // namespace mrcs
