// Writes small glTF files for loader and command-line tests.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace mrcs::test {

inline std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        uint32_t v = data[i] << 16;
        if (i + 1 < data.size()) v |= data[i + 1] << 8;
        if (i + 2 < data.size()) v |= data[i + 2];
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[v & 63] : '=';
    }
    return out;
}

// An 8-bit RGBA PNG with stored (uncompressed) deflate blocks: small enough to write by hand.
inline std::vector<uint8_t> png_rgba(int width, int height, const std::vector<uint8_t>& rgba) {
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto be32 = [](std::vector<uint8_t>& out, uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
    };
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        be32(png, static_cast<uint32_t>(data.size()));
        std::vector<uint8_t> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        uint32_t crc = ~0u;
        for (uint8_t b : body) {
            crc ^= b;
            for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
        png.insert(png.end(), body.begin(), body.end());
        be32(png, ~crc);
    };
    std::vector<uint8_t> header;
    be32(header, static_cast<uint32_t>(width));
    be32(header, static_cast<uint32_t>(height));
    header.insert(header.end(), {8, 6, 0, 0, 0});  // 8 bits, RGBA, deflate, no filter, no interlace
    chunk("IHDR", header);
    std::vector<uint8_t> raw;  // each row: filter type 0, then its pixels
    for (int y = 0; y < height; ++y) {
        raw.push_back(0);
        raw.insert(raw.end(), rgba.begin() + 4 * y * width, rgba.begin() + 4 * (y + 1) * width);
    }
    std::vector<uint8_t> z = {0x78, 0x01};
    for (size_t at = 0; at < raw.size() || at == 0; at += 65535) {
        const uint16_t n = static_cast<uint16_t>(std::min<size_t>(65535, raw.size() - at));
        z.insert(z.end(), {static_cast<uint8_t>(at + n >= raw.size()), static_cast<uint8_t>(n), static_cast<uint8_t>(n >> 8),
                           static_cast<uint8_t>(~n), static_cast<uint8_t>(~n >> 8)});
        z.insert(z.end(), raw.begin() + at, raw.begin() + at + n);
    }
    uint32_t a = 1, b = 0;
    for (uint8_t c : raw) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    be32(z, (b << 16) | a);
    chunk("IDAT", z);
    chunk("IEND", {});
    return png;
}

template <class T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
    std::vector<uint8_t> bytes(v.size() * sizeof(T));
    std::memcpy(bytes.data(), v.data(), bytes.size());
    return bytes;
}

// A glTF document with one embedded buffer that accessors are appended to.
class GltfWriter {
public:
    nlohmann::json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", nlohmann::json::array()}}}},
                          {"nodes", nlohmann::json::array()}, {"meshes", nlohmann::json::array()},
                          {"accessors", nlohmann::json::array()}, {"bufferViews", nlohmann::json::array()},
                          {"materials", nlohmann::json::array()}};

    int floats(const std::vector<float>& v, const char* type, int components) {
        return accessor(bytes_of(v), 5126, v.size() / components, type);
    }
    // Normalized unsigned bytes or shorts.
    template <class T>
    int normalized(const std::vector<T>& v, const char* type, int components) {
        const int a = accessor(bytes_of(v), sizeof(T) == 1 ? 5121 : 5123, v.size() / components, type);
        doc["accessors"][a]["normalized"] = true;
        return a;
    }
    // Makes an accessor sparse: its elements at `at` (u16 indices) become `values`, raw bytes of its
    // component type.
    void make_sparse(int accessor_index, const std::vector<uint16_t>& at, const std::vector<uint8_t>& values) {
        doc["accessors"][accessor_index]["sparse"] = {{"count", at.size()},
                                                      {"indices", {{"bufferView", view(bytes_of(at))}, {"componentType", 5123}}},
                                                      {"values", {{"bufferView", view(values)}}}};
    }
    template <class T>
    int indices(const std::vector<T>& v) {
        const int type = sizeof(T) == 1 ? 5121 : sizeof(T) == 2 ? 5123 : 5125;
        return accessor(bytes_of(v), type, v.size(), "SCALAR");
    }
    int material(const std::vector<float>& colour, const std::vector<float>& emission = {}, float strength = 1.0f) {
        nlohmann::json m = {{"pbrMetallicRoughness", {{"baseColorFactor", {colour[0], colour[1], colour[2], 1.0}}}}};
        if (!emission.empty()) m["emissiveFactor"] = emission;
        if (strength != 1.0f) m["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = strength;
        doc["materials"].push_back(m);
        return static_cast<int>(doc["materials"].size()) - 1;
    }
    // An embedded RGBA PNG texture with the given wrap mode (default clamp to edge); returns its index.
    int texture_rgba(int width, int height, const std::vector<uint8_t>& rgba, int wrap = 33071) {
        doc["images"].push_back({{"uri", "data:image/png;base64," + base64(png_rgba(width, height, rgba))}});
        doc["samplers"].push_back({{"wrapS", wrap}, {"wrapT", wrap}});
        doc["textures"].push_back({{"source", doc["images"].size() - 1}, {"sampler", doc["samplers"].size() - 1}});
        return static_cast<int>(doc["textures"].size()) - 1;
    }
    // Sets an attribute of the first primitive of a mesh.
    void attribute(int mesh, const std::string& name, int accessor_index) {
        doc["meshes"][mesh]["primitives"][0]["attributes"][name] = accessor_index;
    }
    // A mesh of the given triangles; returns its node, added to the scene's roots when root is set.
    int mesh(const std::vector<float>& positions, int index_accessor, int material, nlohmann::json node = {}, bool root = true) {
        nlohmann::json prim = {{"attributes", {{"POSITION", floats(positions, "VEC3", 3)}}}, {"material", material}};
        if (index_accessor >= 0) prim["indices"] = index_accessor;
        doc["meshes"].push_back({{"primitives", {prim}}});
        node["mesh"] = doc["meshes"].size() - 1;
        return add_node(node, root);
    }
    int add_node(const nlohmann::json& node, bool root = true) {
        doc["nodes"].push_back(node);
        const int index = static_cast<int>(doc["nodes"].size()) - 1;
        if (root) doc["scenes"][0]["nodes"].push_back(index);
        return index;
    }
    void camera(const std::vector<float>& translation = {0, 0, 5}, nlohmann::json node = {}) {
        doc["cameras"].push_back({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.01}}}});
        node["camera"] = doc["cameras"].size() - 1;
        node["translation"] = translation;
        add_node(node);
    }
    void light(const nlohmann::json& light, const nlohmann::json& node = {}) {
        doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(light);
        nlohmann::json n = node;
        n["extensions"]["KHR_lights_punctual"]["light"] = doc["extensions"]["KHR_lights_punctual"]["lights"].size() - 1;
        add_node(n);
    }
    // A folder of this process's own: tests that write a scene of the same name run at once (ctest -j).
    static std::filesystem::path folder() {
        const auto dir = std::filesystem::temp_directory_path() / "mrcs_tests" / ("gltf_" + std::to_string(getpid()));
        std::filesystem::create_directories(dir);
        return dir;
    }
    std::string write(const std::string& name) {
        doc["buffers"] = {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
        const auto dir = folder();
        const std::string path = (dir / (name + ".gltf")).string();
        std::ofstream(path) << doc.dump();
        return path;
    }

    // The same document as a binary .glb: a JSON chunk and a BIN chunk holding the buffer.
    std::string write_glb(const std::string& name) {
        doc["buffers"] = {{{"byteLength", bin.size()}}};
        std::string json = doc.dump();
        while (json.size() % 4) json += ' ';
        std::vector<uint8_t> payload = bin;
        while (payload.size() % 4) payload.push_back(0);
        const uint32_t total = 12 + 8 + static_cast<uint32_t>(json.size()) + 8 + static_cast<uint32_t>(payload.size());
        const auto dir = folder();
        const std::string path = (dir / (name + ".glb")).string();
        std::ofstream out(path, std::ios::binary);
        auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
        u32(0x46546C67);  // "glTF"
        u32(2);
        u32(total);
        u32(static_cast<uint32_t>(json.size()));
        u32(0x4E4F534A);  // "JSON"
        out.write(json.data(), static_cast<std::streamsize>(json.size()));
        u32(static_cast<uint32_t>(payload.size()));
        u32(0x004E4942);  // "BIN"
        out.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(payload.size()));
        return path;
    }

private:
    int view(const std::vector<uint8_t>& bytes) {
        while (bin.size() % 4) bin.push_back(0);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}});
        bin.insert(bin.end(), bytes.begin(), bytes.end());
        return static_cast<int>(doc["bufferViews"].size()) - 1;
    }
    int accessor(const std::vector<uint8_t>& bytes, int component_type, size_t count, const char* type) {
        doc["accessors"].push_back({{"bufferView", view(bytes)}, {"componentType", component_type},
                                    {"count", count}, {"type", type}});
        return static_cast<int>(doc["accessors"].size()) - 1;
    }
    std::vector<uint8_t> bin;
};

// The unit quad z = 0 as two triangles, front face +z.
inline const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
inline const std::vector<uint16_t> kQuadIndices = {0, 1, 2, 0, 2, 3};

// A valid scene: a white quad lit by an emissive quad above it, and a camera.
inline GltfWriter lit_quad() {
    GltfWriter w;
    const int white = w.material({0.8f, 0.8f, 0.8f});
    w.mesh(kQuad, w.indices(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}), white);
    const int light = w.material({0, 0, 0}, {1.0f, 0.5f, 0.25f}, 8.0f);
    w.mesh(kQuad, w.indices(std::vector<uint32_t>{0, 2, 1, 0, 3, 2}), light, {{"translation", {0, 0, 2}}});
    w.camera();
    return w;
}

}  // namespace mrcs::test
