#include "mrcs/gltf_loader.h"

#include "mrcs/error_text.h"

#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>

namespace mrcs {

namespace {

float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// tinygltf opens whatever a URI names. Only regular files exist for it, so that a FIFO or a
// device (/dev/zero, /dev/stdin) is "not found" instead of a hang or an endless read.
bool regular_file_exists(const std::string& path, void*) {
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}

Texture::Wrap to_wrap(int mode) {
    switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Texture::Wrap::Clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Texture::Wrap::Mirror;
    default: return Texture::Wrap::Repeat;
    }
}

class Loader {
public:
    Loader(const std::string& path, std::vector<std::string>* warnings) : path_(path), warnings_(warnings) {}

    Scene load() {
        read_model();
        scene_.name = std::filesystem::path(path_).stem().string();
        load_textures();
        load_materials();
        scene_.cameras.resize(model_.cameras.size());
        for (size_t i = 0; i < model_.cameras.size(); ++i) {
            const tinygltf::Camera& c = model_.cameras[i];
            if (c.type != "perspective") fail("camera " + std::to_string(i) + " is not perspective");
            if (!(c.perspective.yfov > 0.0 && c.perspective.yfov < kPi))
                fail("camera " + std::to_string(i) + " has yfov outside (0, pi)");
            scene_.cameras[i].name = c.name;
            scene_.cameras[i].yfov = static_cast<float>(c.perspective.yfov);
            scene_.cameras[i].placed = false;
        }
        if (model_.scenes.empty()) fail("the file has no scene");
        const int scene_index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
        if (scene_index >= static_cast<int>(model_.scenes.size())) fail("default scene index out of range");
        const tinygltf::Scene& gscene = model_.scenes[scene_index];
        for (int root : gscene.nodes) visit_node(root, mat4(1.0f), 0);
        read_image_size(gscene.extras);

        if (scene_.triangles.empty()) fail("the default scene has no triangle geometry");
        scene_.finalize();
        if (!scene_.has_lights())
            fail("the scene has no light (no emissive material and no KHR_lights_punctual point or spot light)");
        return std::move(scene_);
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }
    void warn(const std::string& what) const {
        if (warnings_) warnings_->push_back(path_ + ": " + what);
    }

    void read_model() {
        if (!std::filesystem::is_regular_file(path_)) fail("cannot open file (no such file)");
        tinygltf::TinyGLTF gltf;
        gltf.SetFsCallbacks({&regular_file_exists, &tinygltf::ExpandFilePath, &tinygltf::ReadWholeFile,
                             &tinygltf::WriteWholeFile, nullptr});
        std::string err, warn_text;
        const std::string ext = std::filesystem::path(path_).extension().string();
        const bool ok = (ext == ".glb" || ext == ".GLB") ? gltf.LoadBinaryFromFile(&model_, &err, &warn_text, path_)
                                                         : gltf.LoadASCIIFromFile(&model_, &err, &warn_text, path_);
        if (!warn_text.empty()) warn(bounded_message(warn_text));
        if (!ok) fail(parser_error(err));
    }

    // tinygltf's message, cut to a bound (it quotes a failing data URI whole) and naming the buffer
    // it stopped at: it appends the buffers one by one, so the count read is the bad one's index.
    std::string parser_error(const std::string& err) const {
        if (err.empty()) return "cannot parse glTF";
        const std::string prefix = about_a_buffer(err) ? "buffer " + std::to_string(model_.buffers.size()) + ": " : "";
        return bounded_message(prefix + err);
    }
    // tinygltf's wordings of a bad buffer (not a bufferView): its data URI, its GLB chunk or its
    // file (the "File ..." errors: a missing image file is only a warning).
    static bool about_a_buffer(const std::string& err) {
        for (size_t at = err.find("in Buffer"); at != std::string::npos; at = err.find("in Buffer", at + 1))
            if (err.compare(at + 9, 4, "View") != 0) return true;
        for (const char* wording : {"File not found", "File read error", "File is empty", "File size mismatch",
                                    "Invalid `byteLength'"})
            if (err.find(wording) != std::string::npos) return true;
        return false;
    }

    void read_image_size(const tinygltf::Value& extras) {
        if (!extras.IsObject() || !extras.Has("image_size")) return;
        const tinygltf::Value& v = extras.Get("image_size");
        if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
            fail("extras.image_size must be [width, height]");
        const int w = static_cast<int>(v.Get(0).GetNumberAsDouble()), h = static_cast<int>(v.Get(1).GetNumberAsDouble());
        if (w <= 0 || h <= 0 || w > 65536 || h > 65536) fail("extras.image_size is out of range");
        scene_.image_size = glm::ivec2(w, h);
    }

    void load_textures() {
        for (size_t i = 0; i < model_.textures.size(); ++i) {
            const tinygltf::Texture& t = model_.textures[i];
            Texture tex;
            if (t.source < 0 || t.source >= static_cast<int>(model_.images.size()))
                fail("texture " + std::to_string(i) + " has no valid image source");
            const tinygltf::Image& img = model_.images[t.source];
            if (img.width <= 0 || img.height <= 0 || img.image.empty())
                fail("image " + std::to_string(t.source) + " could not be decoded");
            if (img.bits != 8 && img.bits != 16)
                fail("image " + std::to_string(t.source) + " has an unsupported bit depth");
            tex.width = img.width;
            tex.height = img.height;
            tex.texels.resize(static_cast<size_t>(img.width) * img.height);
            const int comp = img.component;
            const size_t bytes = img.bits / 8;
            const float scale = img.bits == 8 ? 1.0f / 255.0f : 1.0f / 65535.0f;
            if (img.image.size() < tex.texels.size() * comp * bytes)
                fail("image " + std::to_string(t.source) + " has too little pixel data");
            for (size_t p = 0; p < tex.texels.size(); ++p) {
                Color c;
                for (int ch = 0; ch < 3; ++ch) {
                    const int src = comp >= 3 ? ch : 0;
                    const size_t at = (p * comp + src) * bytes;
                    const float raw = bytes == 1 ? img.image[at]
                                                 : static_cast<float>(img.image[at] | (img.image[at + 1] << 8));
                    c[ch] = srgb_to_linear(raw * scale);
                }
                tex.texels[p] = c;
            }
            if (t.sampler >= 0 && t.sampler < static_cast<int>(model_.samplers.size())) {
                tex.wrap_s = to_wrap(model_.samplers[t.sampler].wrapS);
                tex.wrap_t = to_wrap(model_.samplers[t.sampler].wrapT);
            }
            scene_.textures.push_back(std::move(tex));
        }
    }

    void load_materials() {
        for (size_t i = 0; i < model_.materials.size(); ++i) {
            const tinygltf::Material& m = model_.materials[i];
            Material mat;
            mat.name = m.name;
            const auto& f = m.pbrMetallicRoughness.baseColorFactor;
            if (f.size() >= 3) mat.base_color = Color(f[0], f[1], f[2]);
            const int tex = m.pbrMetallicRoughness.baseColorTexture.index;
            if (tex >= 0) {
                if (tex >= static_cast<int>(scene_.textures.size()))
                    fail("material " + std::to_string(i) + " uses texture " + std::to_string(tex) + ", out of range");
                mat.texture = tex;
                const int texcoord = m.pbrMetallicRoughness.baseColorTexture.texCoord;
                if (texcoord != 0) warn("material " + std::to_string(i) + " uses TEXCOORD_" + std::to_string(texcoord) +
                                        "; TEXCOORD_0 is read instead");
            }
            double strength = 1.0;
            auto ext = m.extensions.find("KHR_materials_emissive_strength");
            if (ext != m.extensions.end() && ext->second.Has("emissiveStrength"))
                strength = ext->second.Get("emissiveStrength").GetNumberAsDouble();
            if (m.emissiveFactor.size() >= 3)
                mat.emission = Color(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]) *
                               static_cast<float>(strength);
            if (!(glm::all(glm::greaterThanEqual(mat.base_color, Color(0.0f))) &&
                  glm::all(glm::greaterThanEqual(mat.emission, Color(0.0f))) &&
                  std::isfinite(max_component(mat.emission))))
                fail("material " + std::to_string(i) + " has a negative or non-finite colour");
            scene_.add_material(mat);
        }
        default_material_ = scene_.add_material(Material{"default", Color(0.8f), -1, Color(0.0f)});
    }

    static mat4 local_transform(const tinygltf::Node& node) {
        if (node.matrix.size() == 16) {
            mat4 m;
            for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(node.matrix[i]);
            return m;
        }
        mat4 t(1.0f), r(1.0f), s(1.0f);
        if (node.translation.size() == 3)
            t = glm::translate(mat4(1.0f), vec3(node.translation[0], node.translation[1], node.translation[2]));
        if (node.rotation.size() == 4)
            r = glm::mat4_cast(glm::quat(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                                         static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2])));
        if (node.scale.size() == 3) s = glm::scale(mat4(1.0f), vec3(node.scale[0], node.scale[1], node.scale[2]));
        return t * r * s;
    }

    void visit_node(int index, const mat4& parent, int depth) {
        if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
            fail("node index " + std::to_string(index) + " out of range");
        if (depth > 256) fail("node hierarchy deeper than 256 (a cycle?)");
        const tinygltf::Node& node = model_.nodes[index];
        const mat4 world = parent * local_transform(node);
        for (int i = 0; i < 16; ++i)
            if (!std::isfinite(glm::value_ptr(world)[i])) fail("node " + std::to_string(index) + " has a non-finite transform");

        if (node.mesh >= 0) {
            if (node.mesh >= static_cast<int>(model_.meshes.size())) fail("node " + std::to_string(index) + " uses mesh out of range");
            load_mesh(node.mesh, world);
        }
        if (node.camera >= 0) {
            if (node.camera >= static_cast<int>(scene_.cameras.size()))
                fail("node " + std::to_string(index) + " uses camera out of range");
            Camera& cam = scene_.cameras[node.camera];
            if (!cam.placed) {
                // Cameras are rigid: drop any scale from the world matrix.
                cam.camera_to_world = mat4(vec4(glm::normalize(vec3(world[0])), 0.0f),
                                           vec4(glm::normalize(vec3(world[1])), 0.0f),
                                           vec4(glm::normalize(vec3(world[2])), 0.0f), world[3]);
                cam.placed = true;
            }
        }
        auto light_ext = node.extensions.find("KHR_lights_punctual");
        if (light_ext != node.extensions.end() && light_ext->second.Has("light"))
            load_light(light_ext->second.Get("light").GetNumberAsInt(), world);
        for (int child : node.children) visit_node(child, world, depth + 1);
    }

    void load_light(int index, const mat4& world) {
        if (index < 0 || index >= static_cast<int>(model_.lights.size()))
            fail("KHR_lights_punctual light " + std::to_string(index) + " out of range");
        const tinygltf::Light& l = model_.lights[index];
        const std::string name = "light " + std::to_string(index);
        PunctualLight light;
        if (l.type == "directional") {
            warn(name + " is directional, which is not supported; ignored");
            return;
        }
        if (l.type == "spot") {
            light.type = PunctualLight::Type::Spot;
            if (!(l.spot.outerConeAngle > 0.0 && l.spot.innerConeAngle >= 0.0 && l.spot.innerConeAngle < l.spot.outerConeAngle))
                fail(name + " has invalid cone angles");
            light.cos_outer = static_cast<float>(std::cos(l.spot.outerConeAngle));
            light.cos_inner = static_cast<float>(std::cos(l.spot.innerConeAngle));
        } else if (l.type != "point") {
            fail(name + " has unknown type '" + l.type + "'");
        }
        Color color(1.0f);
        if (l.color.size() >= 3) color = Color(l.color[0], l.color[1], l.color[2]);
        light.intensity = color * static_cast<float>(l.intensity);
        if (!std::isfinite(max_component(light.intensity)) || glm::any(glm::lessThan(light.intensity, Color(0.0f))))
            fail(name + " has a negative or non-finite intensity");
        light.position = vec3(world[3]);
        light.direction = -glm::normalize(vec3(world[2]));
        if (max_component(light.intensity) > 0.0f) scene_.punctual_lights.push_back(light);
    }

    // Reads accessor `index` as `components` floats per element (float or normalized integers).
    std::vector<float> read_floats(int index, int components, const std::string& what) {
        const tinygltf::Accessor& a = accessor(index, what);
        const int expected_type = components == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC3;
        if (a.type != expected_type) fail(what + " accessor " + std::to_string(index) + " has the wrong type");
        size_t comp_size = 0;
        switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: comp_size = 4; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: comp_size = 1; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: comp_size = 2; break;
        default: fail(what + " accessor " + std::to_string(index) + " has an unsupported component type");
        }
        if (comp_size != 4 && !a.normalized)
            fail(what + " accessor " + std::to_string(index) + " has integer components that are not normalized");
        const uint8_t* data = nullptr;
        size_t stride = 0;
        element_span(index, what, comp_size * components, &data, &stride);
        std::vector<float> out(a.count * components);
        for (size_t e = 0; e < a.count; ++e) {
            const uint8_t* p = data + e * stride;
            for (int c = 0; c < components; ++c) {
                float v;
                if (comp_size == 4) {
                    std::memcpy(&v, p + 4 * c, 4);
                } else if (comp_size == 1) {
                    v = p[c] / 255.0f;
                } else {
                    uint16_t s;
                    std::memcpy(&s, p + 2 * c, 2);
                    v = s / 65535.0f;
                }
                if (!std::isfinite(v)) fail(what + " accessor " + std::to_string(index) + " has a NaN or infinite value");
                out[e * components + c] = v;
            }
        }
        return out;
    }

    std::vector<uint32_t> read_indices(int index, const std::string& what) {
        const tinygltf::Accessor& a = accessor(index, what);
        if (a.type != TINYGLTF_TYPE_SCALAR) fail(what + " accessor " + std::to_string(index) + " is not scalar");
        size_t size = 0;
        switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
        default: fail(what + " accessor " + std::to_string(index) + " has an unsupported index type");
        }
        const uint8_t* data = nullptr;
        size_t stride = 0;
        element_span(index, what, size, &data, &stride);
        std::vector<uint32_t> out(a.count);
        for (size_t e = 0; e < a.count; ++e) {
            const uint8_t* p = data + e * stride;
            if (size == 1) out[e] = p[0];
            else if (size == 2) { uint16_t s; std::memcpy(&s, p, 2); out[e] = s; }
            else std::memcpy(&out[e], p, 4);
        }
        return out;
    }

    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
            fail(what + " accessor " + std::to_string(index) + " out of range");
        const tinygltf::Accessor& a = model_.accessors[index];
        if (a.sparse.isSparse) fail(what + " accessor " + std::to_string(index) + " is sparse, which is not supported");
        return a;
    }

    // Checks that every element of the accessor lies inside its bufferView and buffer.
    void element_span(int index, const std::string& what, size_t element_size, const uint8_t** data, size_t* stride) const {
        const tinygltf::Accessor& a = model_.accessors[index];
        const std::string name = what + " accessor " + std::to_string(index);
        if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model_.bufferViews.size()))
            fail(name + " has no valid bufferView");
        const tinygltf::BufferView& view = model_.bufferViews[a.bufferView];
        if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
            fail("bufferView " + std::to_string(a.bufferView) + " has no valid buffer");
        const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
        if (view.byteOffset + view.byteLength > buffer.data.size())
            fail("bufferView " + std::to_string(a.bufferView) + " reaches past the end of buffer " +
                 std::to_string(view.buffer));
        *stride = view.byteStride ? view.byteStride : element_size;
        if (*stride < element_size) fail("bufferView " + std::to_string(a.bufferView) + " has a byteStride smaller than its elements");
        if (a.count > 0 && a.byteOffset + (a.count - 1) * *stride + element_size > view.byteLength)
            fail(name + " reads past the end of bufferView " + std::to_string(a.bufferView) + " (out of range)");
        *data = buffer.data.data() + view.byteOffset + a.byteOffset;
    }

    void load_mesh(int mesh_index, const mat4& world) {
        const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
        const glm::mat3 linear(world);
        const glm::mat3 normal_matrix = glm::transpose(glm::inverse(linear));
        const bool mirrored = glm::determinant(linear) < 0.0f;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = mesh.primitives[pi];
            const std::string what = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(pi);
            const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                warn(what + " is not made of triangles; ignored");
                continue;
            }
            auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) fail(what + " has no POSITION");
            const std::vector<float> pos = read_floats(pos_it->second, 3, what + " POSITION");
            const size_t n = pos.size() / 3;
            std::vector<vec3> positions(n), normals;
            std::vector<vec2> uvs;
            for (size_t i = 0; i < n; ++i) positions[i] = vec3(world * vec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0f));
            if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
                const std::vector<float> nor = read_floats(it->second, 3, what + " NORMAL");
                if (nor.size() != pos.size()) fail(what + " NORMAL count differs from POSITION count");
                normals.resize(n);
                for (size_t i = 0; i < n; ++i) normals[i] = normal_matrix * vec3(nor[3 * i], nor[3 * i + 1], nor[3 * i + 2]);
            }
            if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
                const std::vector<float> tc = read_floats(it->second, 2, what + " TEXCOORD_0");
                if (tc.size() / 2 != n) fail(what + " TEXCOORD_0 count differs from POSITION count");
                uvs.resize(n);
                for (size_t i = 0; i < n; ++i) uvs[i] = vec2(tc[2 * i], tc[2 * i + 1]);
            }
            std::vector<uint32_t> idx;
            if (prim.indices >= 0) {
                idx = read_indices(prim.indices, what + " indices");
                for (uint32_t v : idx)
                    if (v >= n) fail(what + " has index " + std::to_string(v) + " out of range (" + std::to_string(n) + " vertices)");
            } else {
                idx.resize(n);
                for (size_t i = 0; i < n; ++i) idx[i] = static_cast<uint32_t>(i);
            }
            std::vector<glm::uvec3> tris;
            auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
                if (a == b || b == c || a == c) return;
                tris.push_back(mirrored ? glm::uvec3(a, c, b) : glm::uvec3(a, b, c));
            };
            if (mode == TINYGLTF_MODE_TRIANGLES) {
                if (idx.size() % 3 != 0) fail(what + " has an index count that is not a multiple of 3");
                for (size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
            } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                for (size_t i = 0; i + 2 < idx.size(); ++i)
                    i % 2 == 0 ? add(idx[i], idx[i + 1], idx[i + 2]) : add(idx[i + 1], idx[i], idx[i + 2]);
            } else {
                for (size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
            }
            uint32_t material = default_material_;
            if (prim.material >= 0) {
                if (prim.material >= static_cast<int>(model_.materials.size()))
                    fail(what + " uses material " + std::to_string(prim.material) + ", out of range");
                material = static_cast<uint32_t>(prim.material);
            }
            if (!tris.empty()) scene_.add_mesh(positions, tris, material, normals, uvs);
        }
    }

    std::string path_;
    std::vector<std::string>* warnings_;
    tinygltf::Model model_;
    Scene scene_;
    uint32_t default_material_ = 0;
};

}  // namespace

Scene load_gltf(const std::string& path, std::vector<std::string>* warnings) {
    return Loader(path, warnings).load();
}

}  // namespace mrcs
