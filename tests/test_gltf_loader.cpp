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
    EXPECT_TRUE(s.cameras[0].placed);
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
    w.light({{"type", "directional"}, {"intensity", 2}});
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
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("directional"), std::string::npos);
}

TEST(GltfLoader, AlbedoIsTheBaseColorFactorTimesTheDecodedTexture) {
    // A 2x2 sRGB texture: top row red (255,0,0) and mid grey (128,128,128), bottom row black and white.
    test::GltfWriter w = test::lit_quad();
    const std::string dir = (std::filesystem::temp_directory_path() / "mrcs_tests").string();
    std::filesystem::create_directories(dir);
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

TEST(GltfLoader, ReadsTheImageSizeFromExtras) {
    test::GltfWriter w = test::lit_quad();
    w.doc["scenes"][0]["extras"]["image_size"] = {320, 200};
    const Scene s = load_gltf(w.write("extras"));
    ASSERT_TRUE(s.image_size.has_value());
    EXPECT_EQ(*s.image_size, glm::ivec2(320, 200));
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

TEST(GltfLoader, SceneWithoutLight) {
    test::GltfWriter w;
    w.mesh(test::kQuad, w.indices(test::kQuadIndices), w.material({0.5f, 0.5f, 0.5f}));
    w.camera();
    expect_one_line_error(w.write("no_light"), "no light");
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
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mrcs_tests";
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

}  // namespace
}  // namespace mrcs
