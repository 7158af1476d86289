#include "mrcs/gltf_loader.h"

#include "mrcs/camera.h"
#include "mrcs/error_text.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <set>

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

// A sampler's filter for every distance: rays carry no footprint to choose between magnification and
// minification, so the magnification filter, else the minification filter's base (no mipmaps), else LINEAR.
Texture::Filter to_filter(int mag, int min) {
    if (mag == TINYGLTF_TEXTURE_FILTER_NEAREST) return Texture::Filter::Nearest;
    if (mag < 0 && (min == TINYGLTF_TEXTURE_FILTER_NEAREST || min == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST ||
                    min == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR))
        return Texture::Filter::Nearest;
    return Texture::Filter::Linear;
}

// Extensions whose data the loader reads.
const std::set<std::string> kSupportedExtensions = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                                    "KHR_texture_transform"};
// Extensions that only add to or change the metallic-roughness model's specular reflection: a
// render without them is still the file's base material, so they are accepted even when required.
const std::set<std::string> kSpecularOnlyExtensions = {"KHR_materials_specular",   "KHR_materials_ior",
                                                       "KHR_materials_clearcoat",  "KHR_materials_sheen",
                                                       "KHR_materials_iridescence", "KHR_materials_anisotropy"};

// How a material's base colour texture is mapped: its TEXCOORD set and KHR_texture_transform,
// uv' = offset + rotation(scale * uv). The map is affine, so it is applied to the vertices.
struct TextureMapping {
    int set = 0;
    glm::mat2 linear{1.0f};
    vec2 offset{0.0f};
    vec2 apply(vec2 uv) const { return linear * uv + offset; }
};

// Component size in bytes of a glTF componentType the loader reads (0 for the others).
size_t component_size(int type) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

uint32_t read_unsigned(const uint8_t* p, size_t size) {
    if (size == 1) return p[0];
    if (size == 2) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// An accessor's values as floats, `components` per element.
struct Floats {
    std::vector<float> values;
    int components = 0;
    size_t count() const { return values.size() / components; }
    float at(size_t e, int c) const { return values[e * components + c]; }
    vec3 vec3_at(size_t e) const { return vec3(at(e, 0), at(e, 1), at(e, 2)); }
};

class Loader {
public:
    Loader(const std::string& path, std::vector<std::string>* warnings) : path_(path), warnings_(warnings) {}

    Scene load() {
        read_model();
        check_extensions();
        scene_.name = std::filesystem::path(path_).stem().string();
        load_materials();
        read_cameras();
        if (model_.scenes.empty()) fail("the file has no scene");
        const int scene_index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
        if (scene_index >= static_cast<int>(model_.scenes.size())) fail("default scene index out of range");
        const tinygltf::Scene& gscene = model_.scenes[scene_index];
        for (int root : gscene.nodes) visit_node(root, mat4(1.0f), 0);
        read_image_size(gscene.extras);
        if (!model_.animations.empty())
            warn(std::to_string(model_.animations.size()) + " animation(s) ignored: the rest pose is rendered");
        if (!model_.skins.empty())
            warn(std::to_string(model_.skins.size()) + " skin(s) ignored: skinned meshes are rendered as stored (the rest pose)");

        if (scene_.triangles.empty()) fail("the default scene has no triangle geometry");
        if (scene_.cameras.empty()) {
            scene_.cameras.push_back(framing_camera(scene_.geometry_bounds()));
            warn("no camera: using a default camera framing the scene");
        }
        scene_.finalize();
        return std::move(scene_);
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }
    void warn(const std::string& what) const {
        if (warnings_) warnings_->push_back(path_ + ": " + what);
    }
    // The same oddity met again (in every mesh that has it) is reported once.
    void warn_once(const std::string& what) {
        if (warned_.insert(what).second) warn(what);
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

    void check_extensions() {
        for (const std::string& e : model_.extensionsRequired)
            if (!kSupportedExtensions.count(e) && !kSpecularOnlyExtensions.count(e))
                fail("extension " + e + " is required but not supported");
        std::set<std::string> used(model_.extensionsUsed.begin(), model_.extensionsUsed.end());
        used.insert(model_.extensionsRequired.begin(), model_.extensionsRequired.end());
        for (const std::string& e : used)
            if (!kSupportedExtensions.count(e))
                warn("extension " + e + " is not supported; ignored" +
                     (kSpecularOnlyExtensions.count(e) ? " (it only changes specular reflection; the base metallic-roughness material is rendered)" : ""));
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

    // The scene texture of glTF texture `index`, decoded on first use: colour (sRGB: base colour and
    // emissive) or data (linear: metallic-roughness and normal).
    int scene_texture(int index, const std::string& what, bool srgb = true) {
        if (index < 0 || index >= static_cast<int>(model_.textures.size()))
            fail(what + " uses texture " + std::to_string(index) + ", out of range");
        auto [it, added] = textures_.emplace(std::make_pair(index, srgb), static_cast<int>(scene_.textures.size()));
        if (added) scene_.textures.push_back(decode_texture(index, srgb));
        return it->second;
    }

    Texture decode_texture(int index, bool srgb) const {
        const tinygltf::Texture& t = model_.textures[index];
        Texture tex;
        if (t.source < 0 || t.source >= static_cast<int>(model_.images.size()))
            fail("texture " + std::to_string(index) + " has no valid image source");
        const tinygltf::Image& img = model_.images[t.source];
        const std::string name = "image " + std::to_string(t.source);
        if (img.width <= 0 || img.height <= 0 || img.image.empty()) fail(name + " could not be decoded");
        if (img.bits != 8 && img.bits != 16) fail(name + " has an unsupported bit depth");
        if (img.component < 1 || img.component > 4) fail(name + " has an unsupported channel count");
        tex.width = img.width;
        tex.height = img.height;
        tex.texels.resize(static_cast<size_t>(img.width) * img.height);
        const int comp = img.component;
        const size_t bytes = img.bits / 8;
        const float scale = img.bits == 8 ? 1.0f / 255.0f : 1.0f / 65535.0f;
        if (img.image.size() < tex.texels.size() * comp * bytes) fail(name + " has too little pixel data");
        auto channel = [&](size_t p, int ch) {
            const size_t at = (p * comp + ch) * bytes;
            return scale * (bytes == 1 ? img.image[at] : static_cast<float>(img.image[at] | (img.image[at + 1] << 8)));
        };
        // Grey images (1 or 2 channels) spread to RGB; alpha is the last channel of 2 or 4.
        const bool has_alpha = comp == 2 || comp == 4;
        for (size_t p = 0; p < tex.texels.size(); ++p) {
            vec4 c;
            for (int ch = 0; ch < 3; ++ch) {
                const float x = channel(p, comp >= 3 ? ch : 0);
                c[ch] = srgb ? srgb_to_linear(x) : x;
            }
            c.a = has_alpha ? channel(p, comp - 1) : 1.0f;
            tex.texels[p] = c;
        }
        if (t.sampler >= 0 && t.sampler < static_cast<int>(model_.samplers.size())) {
            const tinygltf::Sampler& sampler = model_.samplers[t.sampler];
            tex.wrap_s = to_wrap(sampler.wrapS);
            tex.wrap_t = to_wrap(sampler.wrapT);
            tex.filter = to_filter(sampler.magFilter, sampler.minFilter);
        }
        return tex;
    }

    // The TEXCOORD set and KHR_texture_transform of a textureInfo.
    TextureMapping texture_mapping(int tex_coord, const tinygltf::ExtensionMap& extensions, const std::string& what) const {
        TextureMapping m;
        m.set = tex_coord;
        auto ext = extensions.find("KHR_texture_transform");
        if (ext != extensions.end()) {
            const tinygltf::Value& v = ext->second;
            const std::string name = what + " KHR_texture_transform";
            auto number = [&](const tinygltf::Value& x, const std::string& key) {
                if (!x.IsNumber() || !std::isfinite(x.GetNumberAsDouble())) fail(name + " has a non-numeric " + key);
                return static_cast<float>(x.GetNumberAsDouble());
            };
            auto pair = [&](const std::string& key, vec2 fallback) {
                if (!v.Has(key)) return fallback;
                const tinygltf::Value& x = v.Get(key);
                if (!x.IsArray() || x.ArrayLen() != 2) fail(name + " " + key + " must be an array of 2 numbers");
                return vec2(number(x.Get(0), key), number(x.Get(1), key));
            };
            const vec2 offset = pair("offset", vec2(0.0f)), scale = pair("scale", vec2(1.0f));
            const float rotation = v.Has("rotation") ? number(v.Get("rotation"), "rotation") : 0.0f;
            if (v.Has("texCoord")) m.set = static_cast<int>(number(v.Get("texCoord"), "texCoord"));
            // Columns of rotation x scale: the uvs turn counter-clockwise by `rotation` (the image clockwise).
            const float c = std::cos(rotation), s = std::sin(rotation);
            m.linear = glm::mat2(scale.x * vec2(c, -s), scale.y * vec2(s, c));
            m.offset = offset;
        }
        if (m.set < 0) fail(what + " has a negative texCoord");
        return m;
    }

    // A texture other than the base colour's, mapped at the hit; TEXCOORD_0 and _1 are kept.
    TextureRef texture_ref(int index, int tex_coord, const tinygltf::ExtensionMap& extensions, const std::string& what, bool srgb) {
        TextureRef ref;
        if (index < 0) return ref;
        const TextureMapping m = texture_mapping(tex_coord, extensions, what);
        if (m.set > 1) {
            warn_once(what + " uses TEXCOORD_" + std::to_string(m.set) + "; only TEXCOORD_0 and _1 are read: ignored");
            return ref;
        }
        ref.texture = scene_texture(index, what, srgb);
        ref.set = m.set;
        ref.linear = m.linear;
        ref.offset = m.offset;
        return ref;
    }

    void load_materials() {
        for (size_t i = 0; i < model_.materials.size(); ++i) {
            const tinygltf::Material& m = model_.materials[i];
            const std::string what = "material " + std::to_string(i);
            Material mat;
            mat.name = m.name;
            const auto& f = m.pbrMetallicRoughness.baseColorFactor;
            if (f.size() >= 3) mat.base_color = Color(f[0], f[1], f[2]);
            if (f.size() >= 4) mat.alpha = static_cast<float>(f[3]);
            TextureMapping mapping;
            const tinygltf::TextureInfo& base_texture = m.pbrMetallicRoughness.baseColorTexture;
            if (base_texture.index >= 0) {
                mat.texture = scene_texture(base_texture.index, what);
                mapping = texture_mapping(base_texture.texCoord, base_texture.extensions, what);
            }
            const auto& pbr = m.pbrMetallicRoughness;
            mat.metallic = static_cast<float>(pbr.metallicFactor);
            mat.roughness = static_cast<float>(pbr.roughnessFactor);
            if (!(mat.metallic >= 0.0f && mat.metallic <= 1.0f && mat.roughness >= 0.0f && mat.roughness <= 1.0f))
                fail(what + " has a metallicFactor or roughnessFactor outside [0, 1]");
            mat.metallic_roughness = texture_ref(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                                                 pbr.metallicRoughnessTexture.extensions, what + " metallicRoughnessTexture", false);
            mat.normal = texture_ref(m.normalTexture.index, m.normalTexture.texCoord, m.normalTexture.extensions,
                                     what + " normalTexture", false);
            mat.normal_scale = static_cast<float>(m.normalTexture.scale);
            if (!std::isfinite(mat.normal_scale)) fail(what + " has a non-finite normalTexture scale");
            mat.emissive = texture_ref(m.emissiveTexture.index, m.emissiveTexture.texCoord, m.emissiveTexture.extensions,
                                       what + " emissiveTexture", true);
            if (m.alphaMode == "MASK") mat.alpha_cutoff = static_cast<float>(m.alphaCutoff);
            else if (m.alphaMode == "BLEND") mat.alpha_cutoff = 0.5f;  // no blending: what is mostly opaque is opaque
            else if (m.alphaMode != "OPAQUE" && !m.alphaMode.empty()) fail(what + " has unknown alphaMode '" + m.alphaMode + "'");
            const float cutoff = mat.alpha_cutoff.value_or(0.0f);
            if (!(mat.alpha >= 0.0f && mat.alpha <= 1.0f) || !(cutoff >= 0.0f && std::isfinite(cutoff)))
                fail(what + " has a baseColorFactor alpha outside [0, 1] or a negative or non-finite alphaCutoff");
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
                fail(what + " has a negative or non-finite colour");
            scene_.add_material(mat);
            mappings_.push_back(mapping);
        }
        Material fallback;
        fallback.name = "default";
        default_material_ = scene_.add_material(fallback);
        mappings_.emplace_back();
    }

    // Every glTF camera, placed later by the nodes that use it.
    void read_cameras() {
        for (size_t i = 0; i < model_.cameras.size(); ++i) {
            const tinygltf::Camera& c = model_.cameras[i];
            const std::string what = "camera " + std::to_string(i);
            Camera cam;
            cam.name = c.name;
            if (c.type == "perspective") {
                if (!(c.perspective.yfov > 0.0 && c.perspective.yfov < kPi)) fail(what + " has yfov outside (0, pi)");
                cam.yfov = static_cast<float>(c.perspective.yfov);
            } else if (c.type == "orthographic") {
                if (!(c.orthographic.ymag > 0.0 && std::isfinite(c.orthographic.ymag)))
                    fail(what + " has an ymag that is not a positive number");
                cam.projection = Camera::Projection::Orthographic;
                cam.ymag = static_cast<float>(c.orthographic.ymag);
            } else {
                fail(what + " has unknown type '" + c.type + "'");
            }
            gltf_cameras_.push_back(cam);
        }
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
            // Morph target weights: the node's override the mesh's.
            load_mesh(node.mesh, world, node.weights.empty() ? model_.meshes[node.mesh].weights : node.weights);
        }
        if (node.camera >= 0) {
            if (node.camera >= static_cast<int>(gltf_cameras_.size()))
                fail("node " + std::to_string(index) + " uses camera out of range");
            Camera cam = gltf_cameras_[node.camera];
            if (!node.name.empty()) cam.name = node.name;
            // Cameras are rigid: drop any scale from the world matrix.
            cam.camera_to_world = mat4(vec4(glm::normalize(vec3(world[0])), 0.0f), vec4(glm::normalize(vec3(world[1])), 0.0f),
                                       vec4(glm::normalize(vec3(world[2])), 0.0f), world[3]);
            scene_.cameras.push_back(cam);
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
        if (l.type != "point" && l.type != "spot" && l.type != "directional")
            fail(name + " has unknown type '" + l.type + "'");
        Color color(1.0f);
        if (l.color.size() >= 3) color = Color(l.color[0], l.color[1], l.color[2]);
        const Color intensity = color * static_cast<float>(l.intensity);
        if (!std::isfinite(max_component(intensity)) || glm::any(glm::lessThan(intensity, Color(0.0f))))
            fail(name + " has a negative or non-finite intensity");
        const bool dark = max_component(intensity) <= 0.0f;
        const vec3 axis = -glm::normalize(vec3(world[2]));  // the node's -Z
        if (l.type == "directional") {
            if (!dark) scene_.directional_lights.push_back({axis, intensity});  // intensity is irradiance (lux) here
            return;
        }
        PunctualLight light;
        if (l.type == "spot") {
            light.type = PunctualLight::Type::Spot;
            if (!(l.spot.outerConeAngle > 0.0 && l.spot.innerConeAngle >= 0.0 && l.spot.innerConeAngle < l.spot.outerConeAngle))
                fail(name + " has invalid cone angles");
            light.cos_outer = static_cast<float>(std::cos(l.spot.outerConeAngle));
            light.cos_inner = static_cast<float>(std::cos(l.spot.innerConeAngle));
        }
        light.intensity = intensity;
        light.position = vec3(world[3]);
        light.direction = axis;
        if (!dark) scene_.punctual_lights.push_back(light);
    }

    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
            fail(what + " accessor " + std::to_string(index) + " out of range");
        return model_.accessors[index];
    }

    // Accessor `index` as floats (float components, or normalized unsigned bytes or shorts), of a
    // vector or scalar type with one of the given component counts.
    Floats read_floats(int index, const std::string& what, std::initializer_list<int> allowed) const {
        const tinygltf::Accessor& a = accessor(index, what);
        const std::string name = what + " accessor " + std::to_string(index);
        Floats out;
        for (int n : allowed) {
            const int type = n == 1 ? TINYGLTF_TYPE_SCALAR : n == 2 ? TINYGLTF_TYPE_VEC2 : n == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
            if (a.type == type) out.components = n;
        }
        if (out.components == 0) fail(name + " has the wrong type");
        const size_t size = component_size(a.componentType);
        if (size == 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(name + " has an unsupported component type");
        const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
        if (!is_float && !a.normalized) fail(name + " has integer components that are not normalized");
        const std::vector<uint8_t> bytes = accessor_bytes(index, name, size * out.components);
        const float scale = size == 1 ? 1.0f / 255.0f : 1.0f / 65535.0f;
        out.values.resize(bytes.size() / size);
        for (size_t i = 0; i < out.values.size(); ++i) {
            float v;
            if (is_float) std::memcpy(&v, &bytes[i * 4], 4);
            else v = scale * static_cast<float>(read_unsigned(&bytes[i * size], size));
            if (!std::isfinite(v)) fail(name + " has a NaN or infinite value");
            out.values[i] = v;
        }
        return out;
    }

    std::vector<uint32_t> read_indices(int index, const std::string& what) const {
        const tinygltf::Accessor& a = accessor(index, what);
        const std::string name = what + " accessor " + std::to_string(index);
        if (a.type != TINYGLTF_TYPE_SCALAR) fail(name + " is not scalar");
        const size_t size = component_size(a.componentType);
        if (size == 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) fail(name + " has an unsupported index type");
        const std::vector<uint8_t> bytes = accessor_bytes(index, name, size);
        std::vector<uint32_t> out(a.count);
        for (size_t e = 0; e < a.count; ++e) out[e] = read_unsigned(&bytes[e * size], size);
        return out;
    }

    // An accessor's elements, tightly packed: its bufferView's (zeros without one, as glTF says)
    // with the sparse substitutions applied.
    std::vector<uint8_t> accessor_bytes(int index, const std::string& name, size_t element_size) const {
        const tinygltf::Accessor& a = model_.accessors[index];
        constexpr size_t kMaxElements = size_t(1) << 28;
        if (a.bufferView < 0 && a.count > kMaxElements) fail(name + " has too many elements (" + std::to_string(a.count) + ")");
        std::vector<uint8_t> out;
        if (a.bufferView >= 0) {
            const Span span = view_span(a.bufferView, a.byteOffset, a.count, element_size, name);
            out.resize(a.count * element_size);
            for (size_t e = 0; e < a.count; ++e)
                std::memcpy(&out[e * element_size], span.data + e * span.stride, element_size);
        } else {
            out.assign(a.count * element_size, 0);
        }
        if (!a.sparse.isSparse) return out;

        const size_t count = static_cast<size_t>(std::max(a.sparse.count, 0));
        if (count < 1 || count > a.count) fail(name + " (sparse) has a count outside [1, " + std::to_string(a.count) + "]");
        const size_t index_size = component_size(a.sparse.indices.componentType);
        if (index_size == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            fail(name + " (sparse indices) has an unsupported component type");
        const Span indices = view_span(a.sparse.indices.bufferView, static_cast<size_t>(std::max(a.sparse.indices.byteOffset, 0)),
                                       count, index_size, name + " (sparse indices)");
        const Span values = view_span(a.sparse.values.bufferView, static_cast<size_t>(std::max(a.sparse.values.byteOffset, 0)),
                                      count, element_size, name + " (sparse values)");
        for (size_t k = 0; k < count; ++k) {
            const uint32_t e = read_unsigned(indices.data + k * indices.stride, index_size);
            if (e >= a.count)
                fail(name + " (sparse indices) has index " + std::to_string(e) + " out of range (" + std::to_string(a.count) + " elements)");
            std::memcpy(&out[e * element_size], values.data + k * values.stride, element_size);
        }
        return out;
    }

    struct Span {
        const uint8_t* data;
        size_t stride;
    };
    // The `count` elements of `element_size` bytes at `byte_offset` in a bufferView, checked to lie
    // inside it and its buffer.
    Span view_span(int view_index, size_t byte_offset, size_t count, size_t element_size, const std::string& name) const {
        if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size()))
            fail(name + " has no valid bufferView");
        const std::string view_name = "bufferView " + std::to_string(view_index);
        const tinygltf::BufferView& view = model_.bufferViews[view_index];
        if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
            fail(view_name + " has no valid buffer");
        const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
        if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
            fail(view_name + " reaches past the end of buffer " + std::to_string(view.buffer));
        const size_t stride = view.byteStride ? view.byteStride : element_size;
        if (stride < element_size) fail(view_name + " has a byteStride smaller than its elements");
        const size_t length = view.byteLength;
        const bool fits = count == 0 || (byte_offset <= length && element_size <= length - byte_offset &&
                                         count - 1 <= (length - byte_offset - element_size) / stride);
        if (!fits) fail(name + " reads past the end of " + view_name + " (out of range)");
        return {buffer.data.data() + view.byteOffset + byte_offset, stride};
    }

    // POSITION and NORMAL moved by the morph targets at `weights`.
    void apply_morph_targets(const tinygltf::Primitive& prim, const std::vector<double>& weights, const std::string& what,
                             Floats& positions, Floats* normals) {
        if (prim.targets.empty()) return;
        if (!weights.empty() && weights.size() != prim.targets.size())
            fail(what + " has " + std::to_string(prim.targets.size()) + " morph targets but " + std::to_string(weights.size()) +
                 " weights");
        for (size_t k = 0; k < weights.size(); ++k) {
            const float w = static_cast<float>(weights[k]);
            if (!std::isfinite(w)) fail(what + " has a non-finite morph target weight");
            if (w == 0.0f) continue;
            for (const auto& [attribute, index] : prim.targets[k]) {
                if (attribute != "POSITION" && attribute != "NORMAL") {
                    warn_once("morph targets of " + attribute + " are ignored");
                    continue;
                }
                Floats* target = attribute == "POSITION" ? &positions : normals;
                if (!target) continue;  // a NORMAL target of a primitive without normals
                const Floats delta = read_floats(index, what + " target " + std::to_string(k) + " " + attribute, {3});
                if (delta.values.size() != target->values.size())
                    fail(what + " target " + std::to_string(k) + " " + attribute + " count differs from the attribute's");
                for (size_t i = 0; i < delta.values.size(); ++i) target->values[i] += w * delta.values[i];
            }
        }
    }

    void load_mesh(int mesh_index, const mat4& world, const std::vector<double>& weights) {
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
            uint32_t material = default_material_;
            if (prim.material >= 0) {
                if (prim.material >= static_cast<int>(model_.materials.size()))
                    fail(what + " uses material " + std::to_string(prim.material) + ", out of range");
                material = static_cast<uint32_t>(prim.material);
            }
            auto attribute = [&](const std::string& name) {
                auto it = prim.attributes.find(name);
                return it == prim.attributes.end() ? -1 : it->second;
            };
            // Reads an optional attribute, one element per vertex.
            auto read_attribute = [&](const std::string& name, std::initializer_list<int> components, size_t n) {
                Floats f;
                if (attribute(name) < 0) return f;
                f = read_floats(attribute(name), what + " " + name, components);
                if (f.count() != n) fail(what + " " + name + " count differs from POSITION count");
                return f;
            };
            if (attribute("POSITION") < 0) fail(what + " has no POSITION");
            Floats pos = read_floats(attribute("POSITION"), what + " POSITION", {3});
            const size_t n = pos.count();
            Floats nor = read_attribute("NORMAL", {3}, n);
            apply_morph_targets(prim, weights, what, pos, nor.components ? &nor : nullptr);

            std::vector<vec3> positions(n);
            VertexAttributes attributes;
            for (size_t i = 0; i < n; ++i) positions[i] = vec3(world * vec4(pos.vec3_at(i), 1.0f));
            if (nor.components) {
                attributes.normals.resize(n);
                for (size_t i = 0; i < n; ++i) attributes.normals[i] = normal_matrix * nor.vec3_at(i);
            }
            const TextureMapping& mapping = mappings_[material];
            const Floats tc = read_attribute("TEXCOORD_" + std::to_string(mapping.set), {2}, n);
            if (tc.components) {
                attributes.uvs.resize(n);
                for (size_t i = 0; i < n; ++i) attributes.uvs[i] = mapping.apply(vec2(tc.at(i, 0), tc.at(i, 1)));
            }
            for (int set = 0; set < 2; ++set) {
                const Floats raw = read_attribute("TEXCOORD_" + std::to_string(set), {2}, n);
                if (!raw.components) continue;
                attributes.texcoords[set].resize(n);
                for (size_t i = 0; i < n; ++i) attributes.texcoords[set][i] = vec2(raw.at(i, 0), raw.at(i, 1));
            }
            const Floats tangents = read_attribute("TANGENT", {4}, n);
            if (tangents.components) {
                // Tangents lie in the surface: the node's linear map carries them; a mirroring one flips the bitangent.
                attributes.tangents.resize(n);
                for (size_t i = 0; i < n; ++i)
                    attributes.tangents[i] = vec4(linear * tangents.vec3_at(i), (mirrored ? -1.0f : 1.0f) * tangents.at(i, 3));
            }
            const Floats colors = read_attribute("COLOR_0", {3, 4}, n);
            if (colors.components) {
                attributes.colors.resize(n);
                for (size_t i = 0; i < n; ++i)
                    attributes.colors[i] = vec4(colors.vec3_at(i), colors.components == 4 ? colors.at(i, 3) : 1.0f);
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
            if (!tris.empty()) scene_.add_mesh(positions, tris, material, attributes);
        }
    }

    std::string path_;
    std::vector<std::string>* warnings_;
    tinygltf::Model model_;
    Scene scene_;
    uint32_t default_material_ = 0;
    std::vector<TextureMapping> mappings_;  // per scene material: its base colour texture's mapping
    std::map<std::pair<int, bool>, int> textures_;  // (glTF texture, sRGB) -> scene texture
    std::vector<Camera> gltf_cameras_;      // per glTF camera, not yet placed
    std::set<std::string> warned_;
};

}  // namespace

Scene load_gltf(const std::string& path, std::vector<std::string>* warnings) {
    return Loader(path, warnings).load();
}

std::optional<glm::ivec2> gltf_image_size(const std::string& path) {
    std::error_code error;
    const uintmax_t file_size = std::filesystem::file_size(path, error);
    if (error) return std::nullopt;
    std::ifstream in(path, std::ios::binary);
    // A .glb: a 12-byte header, then the JSON chunk's length, its type and the JSON. Only the JSON
    // is read: the BIN chunk after it can be hundreds of megabytes, and every pass asks.
    char header[20];
    std::string text;
    if (in.read(header, sizeof header) && std::memcmp(header, "glTF", 4) == 0) {
        uint32_t length = 0;
        std::memcpy(&length, header + 12, 4);
        if (length > file_size - sizeof header) return std::nullopt;
        text.resize(length);
        if (!in.read(text.data(), length)) return std::nullopt;
    } else {
        in.clear();
        in.seekg(0);
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
    if (!doc.is_object() || !doc.contains("scenes") || !doc["scenes"].is_array()) return std::nullopt;
    const nlohmann::json index = doc.value("scene", nlohmann::json(0));
    if (!index.is_number_unsigned() || index.get<size_t>() >= doc["scenes"].size()) return std::nullopt;
    const nlohmann::json& scene = doc["scenes"][index.get<size_t>()];
    if (!scene.is_object() || !scene.contains("extras") || !scene["extras"].is_object()) return std::nullopt;
    const nlohmann::json size = scene["extras"].value("image_size", nlohmann::json());
    if (!size.is_array() || size.size() != 2 || !size[0].is_number() || !size[1].is_number()) return std::nullopt;
    const int w = static_cast<int>(size[0].get<double>()), h = static_cast<int>(size[1].get<double>());
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536) return std::nullopt;
    return glm::ivec2(w, h);
}

}  // namespace mrcs
