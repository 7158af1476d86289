#include "mrcs/gltf_loader.h"

#include "mrcs/image_io.h"

#include "gltf_writer.h"
#include "test_scenes.h"

#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace mrcs {
namespace {

std::string load_error(const std::string& path) {
    try {
        load_gltf(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

void expect_one_line_error(const std::string& path, const std::string& fragment) {
    const std::string message = load_error(path);
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(GltfLoader, LoadsGeometryMaterialsLightsAndCamera) {
    const Scene s = load_gltf(test::lit_quad().write("lit_quad"));
    ASSERT_EQ(s.triangles.size(), 4u);
    ASSERT_EQ(s.area_lights.size(), 1u);
    EXPECT_NEAR(s.area_lights[0].area, 1.0f, 1e-6f);
    EXPECT_EQ(s.area_lights[0].radiance, Color(8.0f, 4.0f, 2.0f));  // emissiveFactor x emissive_strength
    // The light quad is wound clockwise seen from +z: its front (emitting) face looks down.
    EXPECT_NEAR(s.triangle_normal(s.area_lights[0].triangles[0]).z, -1.0f, 1e-6f);
    EXPECT_NEAR(s.positions[s.triangles[2].x].z, 2.0f, 1e-6f);  // node translation applied
    ASSERT_EQ(s.cameras.size(), 1u);
    EXPECT_EQ(s.cameras[0].projection, Camera::Projection::Perspective);
    EXPECT_EQ(vec3(s.cameras[0].camera_to_world[3]), vec3(0, 0, 5));
    EXPECT_FLOAT_EQ(s.cameras[0].yfov, 0.8f);
}

TEST(GltfLoader, ReadsBinaryGlb) {
    const Scene s = load_gltf(test::lit_quad().write_glb("lit_quad"));
    EXPECT_EQ(s.triangles.size(), 4u);
    EXPECT_EQ(s.area_lights.size(), 1u);
    EXPECT_EQ(s.area_lights[0].radiance, Color(8.0f, 4.0f, 2.0f));
}

TEST(GltfLoader, ComposesNodeHierarchiesWithMatrixAndTrs) {
    test::GltfWriter w = test::lit_quad();
    // Non-indexed: two triangles as six vertices.
    const int child = w.mesh({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, -1, 0, {{"scale", {2, 2, 2}}}, false);
    const int mid = w.add_node({{"children", {child}}, {"rotation", {0, 0, std::sin(0.25 * kPi), std::cos(0.25 * kPi)}}}, false);
    // Column-major translation by (10, 0, 0).
    w.add_node({{"children", {mid}}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}});
    const Scene s = load_gltf(w.write("hierarchy"));
    ASSERT_EQ(s.triangles.size(), 6u);
    // (1,0,0): scaled to (2,0,0), turned 90 degrees about z to (0,2,0), moved to (10,2,0).
    const vec3 p = s.positions[s.triangles[4].y];
    EXPECT_NEAR(p.x, 10.0f, 1e-5f);
    EXPECT_NEAR(p.y, 2.0f, 1e-5f);
    EXPECT_NEAR(p.z, 0.0f, 1e-5f);
}

TEST(GltfLoader, ReadsEveryIndexType) {
    for (int type : {1, 2, 4}) {
        test::GltfWriter w = test::lit_quad();
        const std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
        int acc = type == 1 ? w.indices(std::vector<uint8_t>(idx.begin(), idx.end()))
                  : type == 2 ? w.indices(std::vector<uint16_t>(idx.begin(), idx.end()))
                              : w.indices(idx);
        w.mesh(test::kQuad, acc, 0, {{"translation", {0, 0, -1}}});
        const Scene s = load_gltf(w.write("index_type"));
        ASSERT_EQ(s.triangles.size(), 6u);
        EXPECT_EQ(s.triangles[4], glm::uvec3(8, 9, 10));
        EXPECT_EQ(s.triangles[5], glm::uvec3(8, 10, 11));
    }
}

TEST(GltfLoader, ReadsPunctualLights) {
    test::GltfWriter w;
    w.mesh(test::kQuad, w.indices(test::kQuadIndices), w.material({0.5f, 0.5f, 0.5f}));
    w.camera();
    w.light({{"type", "point"}, {"color", {1, 0.5, 0.5}}, {"intensity", 4}}, {{"translation", {1, 2, 3}}});
    w.light({{"type", "spot"}, {"intensity", 2}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
            {{"rotation", {std::sin(-0.25 * kPi), 0, 0, std::cos(-0.25 * kPi)}}});
    // A sun tilted 30 degrees about x from straight down: -Z turned by -60 degrees about x.
    const double half = -kPi / 6.0;
    w.light({{"type", "directional"}, {"color", {1, 0.5, 0.25}}, {"intensity", 3}},
            {{"rotation", {std::sin(half), 0, 0, std::cos(half)}}, {"translation", {5, 6, 7}}});
    std::vector<std::string> warnings;
    const Scene s = load_gltf(w.write("punctual"), &warnings);
    ASSERT_EQ(s.punctual_lights.size(), 2u);
    EXPECT_EQ(s.punctual_lights[0].position, vec3(1, 2, 3));
    EXPECT_EQ(s.punctual_lights[0].intensity, Color(4, 2, 2));
    const PunctualLight& spot = s.punctual_lights[1];
    EXPECT_EQ(spot.type, PunctualLight::Type::Spot);
    // -Z rotated by -90 degrees about x points down.
    EXPECT_NEAR(spot.direction.y, -1.0f, 1e-6f);
    EXPECT_EQ(spot.intensity_towards(vec3(0, -1, 0)), Color(2.0f));
    EXPECT_EQ(spot.intensity_towards(glm::normalize(vec3(1, -1, 0))), Color(0.0f));  // 45 degrees: outside the cone
    // The sun travels along its node's -Z (its position is irrelevant), E = color x intensity.
    ASSERT_EQ(s.directional_lights.size(), 1u);
    const DirectionalLight& sun = s.directional_lights[0];
    EXPECT_NEAR(sun.direction.x, 0.0f, 1e-6f);
    EXPECT_NEAR(sun.direction.y, -std::sin(kPi / 3.0f), 1e-6f);
    EXPECT_NEAR(sun.direction.z, -std::cos(kPi / 3.0f), 1e-6f);
    EXPECT_EQ(sun.irradiance, Color(3.0f, 1.5f, 0.75f));
    EXPECT_TRUE(warnings.empty());
}

// What Python's Scene lists as a light's power: its intensity over the sphere, or pi L A.
TEST(Scene, ALightsPowerIsItsIntensityIntegratedOverTheSphere) {
    PunctualLight point;
    point.intensity = Color(1, 2, 3);
    EXPECT_EQ(point.power(), 4.0f * kPi * Color(1, 2, 3));
    for (const auto& [inner, outer] : {std::pair{0.2f, 0.5f}, {0.5f, 0.5f}, {0.0f, 1.5f}, {1.0f, 3.0f}}) {
        PunctualLight spot;
        spot.type = PunctualLight::Type::Spot;
        spot.intensity = Color(2.0f);
        spot.direction = vec3(0, 0, -1);
        spot.cos_inner = std::cos(inner);
        spot.cos_outer = std::cos(outer);
        // The falloff depends on the angle to the axis only: 2 pi times its integral over cos.
        constexpr int kSteps = 200000;
        double integral = 0.0;
        for (int k = 0; k < kSteps; ++k) {
            const float c = -1.0f + 2.0f * (k + 0.5f) / kSteps, s = std::sqrt(1.0f - c * c);
            integral += spot.intensity_towards(vec3(s, 0.0f, -c)).r * 2.0 / kSteps;
        }
        EXPECT_NEAR(spot.power().r, 2.0 * kPi * integral, 1e-4 * 2.0 * kPi * integral) << inner << " " << outer;
    }
    AreaLight area;
    area.radiance = Color(40, 36, 30);
    area.area = 0.2f;
    EXPECT_EQ(area.power(), kPi * Color(40, 36, 30) * 0.2f);
}

TEST(GltfLoader, AlbedoIsTheBaseColorFactorTimesTheDecodedTexture) {
    // A 2x2 sRGB texture: top row red (255,0,0) and mid grey (128,128,128), bottom row black and white.
    test::GltfWriter w = test::lit_quad();
    const std::string dir = test::GltfWriter::folder().string();  // where the scene is written
    write_png(dir + "/texture.png", 2, 2, {255, 0, 0, 128, 128, 128, 0, 0, 0, 255, 255, 255});
    w.doc["images"] = {{{"uri", "texture.png"}}};
    w.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};  // clamp to edge
    w.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
    w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 1.0, 1.0, 1.0};
    w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    // uv (0,0) at the first vertex: glTF's origin is the image's top-left corner.
    w.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = static_cast<int>(w.doc["accessors"].size());
    const std::vector<float> uv = {0, 0, 1, 0, 1, 1, 0, 1};
    w.floats(uv, "VEC2", 2);
    const Scene s = load_gltf(w.write("texture"));
    ASSERT_EQ(s.textures.size(), 1u);
    const float grey = std::pow((128.0f / 255.0f + 0.055f) / 1.055f, 2.4f);
    // Texel centres: (0.25, 0.25) is the red texel, (0.75, 0.25) the grey one, (0.75, 0.75) white.
    auto albedo_at = [&](float u, float v) {
        // The quad's first triangle is (0,0), (1,0), (1,1) in uv: barycentrics b1 = u - v, b2 = v.
        return s.surface_at(0, u - v, v, vec3(0, 0, -1)).albedo;
    };
    // (0.25, 0.1) lies between the top texel row and the edge: clamping keeps it red.
    const Color red = albedo_at(0.25f, 0.1f), grey_texel = albedo_at(0.75f, 0.25f), white = albedo_at(0.75f, 0.75f);
    EXPECT_NEAR(red.r, 0.5f, 1e-4f);
    EXPECT_NEAR(red.g, 0.0f, 1e-4f);
    EXPECT_NEAR(albedo_at(0.25f, 0.25f).r, 0.5f, 1e-4f);
    EXPECT_NEAR(grey_texel.g, grey, 1e-4f);
    EXPECT_NEAR(grey_texel.r, 0.5f * grey, 1e-4f);
    EXPECT_NEAR(white.b, 1.0f, 1e-4f);
}

// Albedo and alpha mask of the white quad of lit_quad (mesh 0) at quad point (x, y), in its first
// triangle (0,0), (1,0), (1,1): barycentrics x - y and y.
Color albedo_at(const Scene& s, float x, float y) { return s.surface_at(0, x - y, y, vec3(0, 0, -1)).albedo; }
bool cut_out_at(const Scene& s, float x, float y) { return s.cut_out(0, x - y, y); }

// The quad's uvs are its (x, y) positions.
const std::vector<float> kQuadUvs = {0, 0, 1, 0, 1, 1, 0, 1};

TEST(GltfLoader, AlphaMaskCutsWhereFactorTimesTextureTimesVertexAlphaIsBelowTheCutoff) {
    // Texel 0 opaque, texel 1 of alpha 128/255; the factor's alpha is 0.8.
    for (const char* mode : {"MASK", "BLEND", "OPAQUE"}) {
        test::GltfWriter w = test::lit_quad();
        const int texture = w.texture_rgba(2, 1, {255, 255, 255, 255, 255, 255, 255, 128});
        w.doc["materials"][0]["pbrMetallicRoughness"] = {{"baseColorFactor", {1, 1, 1, 0.8}},
                                                          {"baseColorTexture", {{"index", texture}}}};
        w.doc["materials"][0]["alphaMode"] = mode;
        if (std::string(mode) == "MASK") w.doc["materials"][0]["alphaCutoff"] = 0.45;
        w.attribute(0, "TEXCOORD_0", w.floats(kQuadUvs, "VEC2", 2));
        const Scene s = load_gltf(w.write("alpha_mask"));
        EXPECT_EQ(s.alpha_tested(0), std::string(mode) != "OPAQUE") << mode;
        EXPECT_FALSE(cut_out_at(s, 0.25f, 0.1f)) << mode;  // 0.8 x 1: kept at 0.45 and at BLEND's 0.5
        // 0.8 x 128/255 = 0.40: below both cutoffs (MASK's 0.45, BLEND's 0.5); opaque keeps it.
        EXPECT_EQ(cut_out_at(s, 0.75f, 0.1f), std::string(mode) != "OPAQUE") << mode;
        EXPECT_FALSE(s.alpha_tested(2)) << "the light quad stays opaque";
    }
    // Without alphaCutoff, MASK cuts at 0.5; a vertex alpha of 0.5 halves the alpha everywhere.
    test::GltfWriter w = test::lit_quad();
    w.doc["materials"][0]["alphaMode"] = "MASK";
    w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1, 1, 1, 0.9};
    w.attribute(0, "COLOR_0", w.floats({1, 1, 1, 0.5f, 1, 1, 1, 0.5f, 1, 1, 1, 0.5f, 1, 1, 1, 0.5f}, "VEC4", 4));
    EXPECT_TRUE(cut_out_at(load_gltf(w.write("vertex_alpha")), 0.5f, 0.2f));  // 0.9 x 0.5 < 0.5
    w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1, 1, 1, 1};
    EXPECT_FALSE(cut_out_at(load_gltf(w.write("vertex_alpha")), 0.5f, 0.2f));  // 1 x 0.5 = 0.5: kept
}

TEST(GltfLoader, VertexColoursMultiplyTheAlbedoInEveryEncoding) {
    // Vertices red, green, blue and white, as float vec3, normalized u8 vec4 and u16 vec4.
    const std::vector<float> rgb = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    for (int encoding = 0; encoding < 3; ++encoding) {
        test::GltfWriter w = test::lit_quad();
        std::vector<uint8_t> u8;
        std::vector<uint16_t> u16;
        for (size_t i = 0; i < rgb.size(); ++i) {
            u8.push_back(static_cast<uint8_t>(255 * rgb[i]));
            u16.push_back(static_cast<uint16_t>(65535 * rgb[i]));
            if (i % 3 == 2) {
                u8.push_back(255);
                u16.push_back(65535);
            }
        }
        w.attribute(0, "COLOR_0", encoding == 0 ? w.floats(rgb, "VEC3", 3)
                                  : encoding == 1 ? w.normalized(u8, "VEC4", 4)
                                                  : w.normalized(u16, "VEC4", 4));
        const Scene s = load_gltf(w.write("vertex_colours"));
        EXPECT_EQ(albedo_at(s, 0, 0), Color(0.8f, 0, 0)) << encoding;      // at the red vertex
        EXPECT_EQ(albedo_at(s, 1, 1), Color(0, 0, 0.8f)) << encoding;      // at the blue vertex
        const Color centre = albedo_at(s, 2.0f / 3.0f, 1.0f / 3.0f);       // the triangle's centroid
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(centre[c], 0.8f / 3.0f, 1e-6f) << encoding;
        EXPECT_EQ(s.surface_at(3, 0.0f, 0.0f, vec3(0, 0, -1)).albedo, Color(0.0f)) << "the light quad has none";
    }
}

TEST(GltfLoader, BaseColourTextureUsesItsTexCoordSetAndKhrTextureTransform) {
    // 2 x 2 texels: red, green on the top row; blue, white below. Repeat wrap.
    const std::vector<uint8_t> texels = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    const std::vector<float> uvs = kQuadUvs;
    for (int encoding = 0; encoding < 3; ++encoding) {
        test::GltfWriter w = test::lit_quad();
        const int texture = w.texture_rgba(2, 2, texels, 10497);
        // The transform's own texCoord (1) overrides the textureInfo's (0), whose uvs are all zero.
        // The spec's example: offset (0, 1), rotation pi/2, scale 0.5 maps the unit square onto
        // the lower left quadrant turned clockwise: uv (0.5, 0.5) lands on the blue texel's centre.
        w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {1, 1, 1, 1};
        w.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
            {"index", texture}, {"texCoord", 0},
            {"extensions", {{"KHR_texture_transform", {{"offset", {0, 1}}, {"rotation", kPi / 2}, {"scale", {0.5, 0.5}}, {"texCoord", 1}}}}}};
        w.doc["extensionsUsed"] = {"KHR_texture_transform"};
        w.attribute(0, "TEXCOORD_0", w.floats(std::vector<float>(8, 0.0f), "VEC2", 2));
        std::vector<uint8_t> u8(uvs.begin(), uvs.end());
        std::vector<uint16_t> u16(uvs.begin(), uvs.end());
        for (auto& x : u8) x *= 255;
        for (auto& x : u16) x *= 65535;
        w.attribute(0, "TEXCOORD_1", encoding == 0 ? w.floats(uvs, "VEC2", 2)
                                     : encoding == 1 ? w.normalized(u8, "VEC2", 2)
                                                     : w.normalized(u16, "VEC2", 2));
        std::vector<std::string> warnings;
        const Scene s = load_gltf(w.write("texture_transform"), &warnings);
        EXPECT_TRUE(warnings.empty()) << warnings[0];
        // Turned the other way, (0.5, 0.5) would land on the green texel.
        const Color c = albedo_at(s, 0.5f, 0.5f);
        EXPECT_NEAR(c.b, 1.0f, 1e-5f) << encoding;
        EXPECT_NEAR(c.r + c.g, 0.0f, 1e-5f) << encoding;
    }
}

TEST(GltfLoader, SamplersWrapRepeatMirrorAndClamp) {
    // 2 x 1 texels, red then green, sampled left of and right of the unit square.
    test::GltfWriter w = test::lit_quad();
    for (int wrap : {10497, 33648, 33071}) {  // REPEAT, MIRRORED_REPEAT, CLAMP_TO_EDGE
        const int m = w.material({1, 1, 1});
        w.doc["materials"][m]["pbrMetallicRoughness"]["baseColorTexture"] = {
            {"index", w.texture_rgba(2, 1, {255, 0, 0, 255, 0, 255, 0, 255}, wrap)}};
    }
    const Scene s = load_gltf(w.write("wrap_modes"));
    ASSERT_EQ(s.textures.size(), 3u);
    const Color red(1, 0, 0), green(0, 1, 0);
    auto at = [&](int t, float u) { return Color(s.textures[t].sample(vec2(u, 0.5f))); };
    EXPECT_EQ(at(0, 1.25f), red);     // repeat: 0.25
    EXPECT_EQ(at(0, -0.25f), green);  // repeat: 0.75
    EXPECT_EQ(at(1, 1.25f), green);   // mirror: 0.75
    EXPECT_EQ(at(1, -0.25f), red);    // mirror: 0.25
    EXPECT_EQ(at(2, 1.25f), green);   // clamp: the right edge
    EXPECT_EQ(at(2, -0.25f), red);    // clamp: the left edge
}

TEST(GltfLoader, SparseAccessorsSubstituteOnTheirBaseOrOnZeros) {
    test::GltfWriter w = test::lit_quad();
    // POSITION of the white quad: vertex 2 moves up to z = 0.5.
    const int position = w.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    w.make_sparse(position, {2}, test::bytes_of(std::vector<float>{1, 1, 0.5f}));
    // Its indices: the last one, 3, becomes 1.
    w.make_sparse(w.doc["meshes"][0]["primitives"][0]["indices"], {5}, test::bytes_of(std::vector<uint16_t>{1}));
    // A third quad whose positions have no bufferView: zeros, then vertices 1 to 3 substituted.
    const int node = w.mesh(test::kQuad, w.indices(test::kQuadIndices), 0, {{"translation", {0, 0, -1}}});
    const int zeros = w.doc["meshes"][w.doc["nodes"][node]["mesh"].get<int>()]["primitives"][0]["attributes"]["POSITION"];
    w.doc["accessors"][zeros].erase("bufferView");
    w.make_sparse(zeros, {1, 2, 3}, test::bytes_of(std::vector<float>{1, 0, 0, 1, 1, 0, 0, 1, 0}));
    const Scene s = load_gltf(w.write("sparse"));
    ASSERT_EQ(s.triangles.size(), 6u);
    EXPECT_EQ(s.positions[2], vec3(1, 1, 0.5f));
    EXPECT_EQ(s.positions[1], vec3(1, 0, 0));
    EXPECT_EQ(s.triangles[1], glm::uvec3(0, 2, 1));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(s.positions[8 + i], vec3(test::kQuad[3 * i], test::kQuad[3 * i + 1], -1.0f)) << i;

    w.make_sparse(position, {9}, test::bytes_of(std::vector<float>{1, 1, 0.5f}));
    expect_one_line_error(w.write("sparse_range"), "POSITION accessor " + std::to_string(position) +
                                                       " (sparse indices) has index 9 out of range (4 elements)");
}

TEST(GltfLoader, RequiredExtensionsWeCannotHonourAreErrorsOthersAWarningEach) {
    test::GltfWriter w = test::lit_quad();
    w.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    w.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    expect_one_line_error(w.write("required_extension"), "extension KHR_draco_mesh_compression is required but not supported");

    w.doc["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_variants", "KHR_materials_clearcoat",
                               "KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_specular"};
    w.doc["extensionsRequired"] = {"KHR_materials_specular", "KHR_texture_transform"};  // specular only: ignorable
    std::vector<std::string> warnings;
    load_gltf(w.write("used_extensions"), &warnings);
    ASSERT_EQ(warnings.size(), 3u);
    const char* ignored[] = {"KHR_materials_clearcoat", "KHR_materials_specular", "KHR_materials_variants"};
    for (int i = 0; i < 3; ++i) {
        EXPECT_NE(warnings[i].find("extension " + std::string(ignored[i]) + " is not supported; ignored"), std::string::npos)
            << warnings[i];
        EXPECT_EQ(warnings[i].find("specular reflection") != std::string::npos, i < 2) << warnings[i];
    }
}

TEST(GltfLoader, MorphTargetsAtTheNodesWeightsElseTheMeshsAnimationsAndSkinsIgnored) {
    for (bool node_weights : {false, true}) {
        test::GltfWriter w = test::lit_quad();
        // Target 0 lifts vertex 2 by 1 and turns its normal; target 1 moves its uvs (ignored).
        w.attribute(0, "NORMAL", w.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3));
        w.attribute(0, "TEXCOORD_0", w.floats(kQuadUvs, "VEC2", 2));
        const int lift = w.floats({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, "VEC3", 3);
        const int turn = w.floats({0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0}, "VEC3", 3);
        const int shift = w.floats(kQuadUvs, "VEC2", 2);
        w.doc["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", lift}, {"NORMAL", turn}}, {{"TEXCOORD_0", shift}}};
        w.doc["meshes"][0]["weights"] = {0.5, 1.0};
        if (node_weights) w.doc["nodes"][0]["weights"] = {0.25, 1.0};
        // The same mesh twice: its ignored target is said once.
        w.add_node({{"mesh", 0}, {"translation", {0, 0, -3}}});
        w.doc["animations"] = {{{"channels", nlohmann::json::array()}, {"samplers", nlohmann::json::array()}}};
        w.doc["skins"] = {{{"joints", {0}}}};
        std::vector<std::string> warnings;
        const Scene s = load_gltf(w.write("morph"), &warnings);
        const float weight = node_weights ? 0.25f : 0.5f;
        EXPECT_EQ(s.positions[2], vec3(1, 1, weight));
        EXPECT_EQ(s.positions[1], vec3(1, 0, 0));
        EXPECT_NEAR(glm::dot(s.normals[2], glm::normalize(vec3(2 * weight, 0, 1))), 1.0f, 1e-6f);
        EXPECT_EQ(s.uvs[2], vec2(1, 1));
        ASSERT_EQ(warnings.size(), 3u);
        EXPECT_NE(warnings[0].find("morph targets of TEXCOORD_0 are ignored"), std::string::npos) << warnings[0];
        EXPECT_NE(warnings[1].find("1 animation(s) ignored: the rest pose is rendered"), std::string::npos) << warnings[1];
        EXPECT_NE(warnings[2].find("1 skin(s) ignored"), std::string::npos) << warnings[2];
    }
}

TEST(GltfLoader, ReadsTheImageSizeFromExtras) {
    test::GltfWriter w = test::lit_quad();
    w.doc["scenes"][0]["extras"]["image_size"] = {320, 200};
    for (const std::string& path : {w.write("extras"), w.write_glb("extras")}) {
        const Scene s = load_gltf(path);
        ASSERT_TRUE(s.image_size.has_value()) << path;
        EXPECT_EQ(*s.image_size, glm::ivec2(320, 200)) << path;
        // From the JSON alone, before any load: the same size.
        EXPECT_EQ(gltf_image_size(path), std::optional<glm::ivec2>(glm::ivec2(320, 200))) << path;
    }
}

// A .glb whose JSON chunk claims more bytes than the file has, a file too short for a header, no
// file: no size (the load then says what is wrong).
TEST(GltfLoader, TheImageSizeOfABrokenFileIsNone) {
    test::GltfWriter w = test::lit_quad();
    w.doc["scenes"][0]["extras"]["image_size"] = {320, 200};
    const std::string glb = w.write_glb("broken_size");
    const uint32_t too_long = 0xfffffff0u;  // 4 GB: nothing may be allocated for it
    std::fstream(glb, std::ios::in | std::ios::out | std::ios::binary)
        .seekp(12)  // the JSON chunk's length
        .write(reinterpret_cast<const char*>(&too_long), sizeof too_long);
    EXPECT_FALSE(gltf_image_size(glb).has_value());
    const std::string stub = (std::filesystem::path(glb).parent_path() / "stub.glb").string();
    std::ofstream(stub, std::ios::binary) << "glTF";
    EXPECT_FALSE(gltf_image_size(stub).has_value());
    EXPECT_FALSE(gltf_image_size(stub + ".missing").has_value());
}

TEST(GltfLoader, LoadsTheShippedScenes) {
    for (const char* name : {"cornell_box", "holed_wall", "stress"}) {
        const Scene s = load_gltf(test::scene_path(name));
        EXPECT_TRUE(s.has_lights()) << name;
        EXPECT_FALSE(s.cameras.empty()) << name;
    }
    EXPECT_GE(load_gltf(test::scene_path("stress")).triangles.size(), 100000u);
    EXPECT_EQ(load_gltf(test::scene_path("holed_wall")).cameras.size(), 2u);
}

TEST(GltfLoader, MissingFile) {
    expect_one_line_error("/nonexistent/scene.gltf", "no such file");
}

TEST(GltfLoader, MalformedJson) {
    const std::string path = test::lit_quad().write("malformed");
    std::ofstream(path) << "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
    const std::string message = load_error(path);
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(GltfLoader, AccessorOutOfRange) {
    test::GltfWriter w = test::lit_quad();
    w.doc["accessors"][0]["count"] = 1000;
    expect_one_line_error(w.write("accessor_range"), "out of range");
}

TEST(GltfLoader, IndexOutOfRange) {
    test::GltfWriter w = test::lit_quad();
    w.mesh(test::kQuad, w.indices(std::vector<uint16_t>{0, 1, 7}), 0);
    expect_one_line_error(w.write("index_range"), "index 7 out of range");
}

TEST(GltfLoader, NanVertex) {
    test::GltfWriter w = test::lit_quad();
    w.mesh({0, 0, 0, 1, 0, 0, 0, std::nanf(""), 0}, -1, 0);
    expect_one_line_error(w.write("nan_vertex"), "NaN");
}

// A sky from the command line may light it: the pipeline refuses it only without one (test_cli).
TEST(GltfLoader, SceneWithoutLightLoadsWithNone) {
    test::GltfWriter w;
    w.mesh(test::kQuad, w.indices(test::kQuadIndices), w.material({0.5f, 0.5f, 0.5f}));
    w.camera();
    const Scene s = load_gltf(w.write("no_light"));
    EXPECT_FALSE(s.has_lights());
}

TEST(GltfLoader, BadNodeReference) {
    test::GltfWriter w = test::lit_quad();
    w.doc["scenes"][0]["nodes"].push_back(99);
    expect_one_line_error(w.write("bad_node"), "node index 99 out of range");
}

// tinygltf quotes a data URI it cannot decode whole: 134 KB of base64 in one message.
TEST(GltfLoader, ABufferShorterThanItsByteLengthIsAShortErrorNamingTheBuffer) {
    test::GltfWriter w = test::lit_quad();
    w.floats(std::vector<float>(30000, 0.5f), "VEC3", 3);  // 120 kB of buffer, 160 kB of base64
    const std::string path = w.write("short_buffer");
    nlohmann::json doc = nlohmann::json::parse(std::ifstream(path));
    doc["buffers"][0]["byteLength"] = doc["buffers"][0]["byteLength"].get<size_t>() + 4;
    std::ofstream(path) << doc.dump();
    const std::string message = load_error(path);
    EXPECT_EQ(message.rfind(path + ": buffer 0: ", 0), 0u) << message;
    EXPECT_LT(message.size(), 300u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// A URI naming a FIFO blocked tinygltf (its fopen waits for a writer); a device is no file either.
TEST(GltfLoader, BuffersAreReadOnlyFromRegularFiles) {
    const std::filesystem::path dir = test::GltfWriter::folder();
    const std::string fifo = (dir / "buffer_fifo.bin").string();
    std::filesystem::remove(fifo);
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    for (const std::string& uri : {fifo, std::string("/dev/zero")}) {
        test::GltfWriter w = test::lit_quad();
        const std::string path = w.write("device_buffer");
        nlohmann::json doc = nlohmann::json::parse(std::ifstream(path));
        doc["buffers"][0]["uri"] = uri;
        std::ofstream(path) << doc.dump();
        expect_one_line_error(path, "buffer 0: ");
        EXPECT_NE(load_error(path).find("not found"), std::string::npos) << load_error(path);
    }
    std::filesystem::remove(fifo);
}

// --materials gltf reads pbrMetallicRoughness's factors times the metallicRoughnessTexture's B and G
// (linear, not sRGB), the sampler's NEAREST filter and the normal map (tangent along +u without
// TANGENT); --materials lambert reads the albedo alone.
TEST(GltfLoader, MetallicRoughnessNormalMapAndNearestSamplerWithGltfMaterials) {
    test::GltfWriter w = test::lit_quad();
    const int mr = w.texture_rgba(2, 1, {0, 255, 128, 255, 0, 64, 255, 255});
    w.doc["samplers"][mr]["magFilter"] = 9728;  // NEAREST
    const int normal = w.texture_rgba(1, 1, {191, 128, 255, 255});
    auto& m = w.doc["materials"][0];
    m["pbrMetallicRoughness"]["metallicFactor"] = 0.5;
    m["pbrMetallicRoughness"]["roughnessFactor"] = 0.8;
    m["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", mr}};
    m["normalTexture"] = {{"index", normal}};
    w.attribute(0, "TEXCOORD_0", w.floats(kQuadUvs, "VEC2", 2));
    Scene s = load_gltf(w.write("metallic_roughness"));
    s.material_model = MaterialModel::Gltf;
    auto hit = [&](float x, float y) { return s.surface_at(0, x - y, y, vec3(0, 0, -1)); };
    // Nearest: u = 0.45 is still texel 0, all of it.
    for (float x : {0.2f, 0.45f}) {
        EXPECT_FLOAT_EQ(hit(x, 0.1f).brdf.roughness, 0.8f);
        EXPECT_FLOAT_EQ(hit(x, 0.1f).brdf.metallic, 0.5f * 128.0f / 255.0f);
    }
    EXPECT_FLOAT_EQ(hit(0.8f, 0.1f).brdf.roughness, 0.8f * 64.0f / 255.0f);
    EXPECT_FLOAT_EQ(hit(0.8f, 0.1f).brdf.metallic, 0.5f);
    EXPECT_FALSE(hit(0.8f, 0.1f).brdf.is_lambertian());
    EXPECT_EQ(hit(0.8f, 0.1f).brdf.base_color, hit(0.8f, 0.1f).albedo);
    // The normal map's (0.498, 0.004, 1) about the quad's +z, tangent +x: tilted 26.5 degrees towards +x.
    const vec3 n = hit(0.5f, 0.2f).shading_normal;
    EXPECT_NEAR(n.x, 0.446f, 2e-3f);
    EXPECT_NEAR(n.y, 0.0035f, 2e-3f);
    EXPECT_NEAR(n.z, 0.895f, 2e-3f);
    s.material_model = MaterialModel::Lambert;
    EXPECT_TRUE(hit(0.8f, 0.1f).brdf.is_lambertian());
    EXPECT_EQ(hit(0.5f, 0.2f).shading_normal, vec3(0, 0, 1));
}

}  // namespace
}  // namespace mrcs
