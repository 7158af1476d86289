// The scene as mrcs sees it: world-space triangles with glTF metallic-roughness materials, area and
// punctual lights and cameras. Built by the glTF loader or by hand in tests.
#pragma once

#include "mrcs/brdf.h"
#include "mrcs/common.h"

#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// An RGBA texture (RGB sRGB-decoded unless it holds data, alpha linear), sampled with glTF's wrap
// modes and its sampler's filter. Rays carry no footprint, so there is no minification: the
// magnification filter (else the minification filter's base, else LINEAR) serves every distance.
struct Texture {
    enum class Wrap { Repeat, Clamp, Mirror };
    enum class Filter { Linear, Nearest };
    int width = 0, height = 0;
    std::vector<vec4> texels;  // linear RGB and alpha, row-major, top row first (glTF's uv origin)
    Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
    Filter filter = Filter::Linear;
    vec4 sample(vec2 uv, Filter with) const;
    vec4 sample(vec2 uv) const { return sample(uv, filter); }
};

// A material's texture other than the base colour's: the texture, its TEXCOORD set and its
// KHR_texture_transform (uv' = linear uv + offset), applied at the hit.
struct TextureRef {
    int texture = -1;  // index into Scene::textures; -1: none
    int set = 0;       // TEXCOORD_0 or TEXCOORD_1
    glm::mat2 linear{1.0f};
    vec2 offset{0.0f};
};

struct Material {
    std::string name;
    Color base_color{0.8f};   // baseColorFactor.rgb
    int texture = -1;         // baseColorTexture, index into Scene::textures
    Color emission{0.0f};     // emissiveFactor x emissive_strength: radiance Le of the front face
    float alpha = 1.0f;       // baseColorFactor.a
    // alphaMode MASK (BLEND is read as MASK at 0.5): where alpha x texture alpha x vertex alpha is
    // below the cutoff the surface is a hole, empty space for every ray. Unset: opaque.
    std::optional<float> alpha_cutoff;
    // pbrMetallicRoughness (read by --materials gltf): the factors, x the texture's B and G channels.
    // A material built in code is a rough dielectric; the loader sets the file's (glTF's default metallic is 1).
    float metallic = 0.0f, roughness = 1.0f;
    TextureRef metallic_roughness;
    TextureRef normal;           // tangent-space normal map
    float normal_scale = 1.0f;   // its scale
    TextureRef emissive;         // x emission (sRGB)
};

// An isotropic point or a glTF spot light (radiant intensity in W/sr).
struct PunctualLight {
    enum class Type { Point, Spot };
    Type type = Type::Point;
    vec3 position{0.0f};
    vec3 direction{0.0f, 0.0f, -1.0f};  // spot axis (the node's -Z)
    Color intensity{1.0f};
    float cos_outer = -1.0f, cos_inner = -1.0f;
    // Intensity towards unit direction w (glTF's smooth spot falloff).
    Color intensity_towards(const vec3& w) const;
    // Radiant flux (W): intensity_towards integrated over the sphere.
    Color power() const;
};

// A sun (KHR_lights_punctual `directional`): parallel light of irradiance E (W/m^2 on a plane
// perpendicular to it), without attenuation.
struct DirectionalLight {
    vec3 direction{0.0f, -1.0f, 0.0f};  // unit, the way the light travels (the node's -Z)
    Color irradiance{1.0f};
};

// One emissive primitive: its front faces (counter-clockwise) radiate Le.
struct AreaLight {
    std::vector<uint32_t> triangles;
    Color radiance{0.0f};
    float area = 0.0f;
    // Radiant flux (W) of a Lambertian emitter radiating from one side: pi x radiance x area.
    Color power() const { return kPi * radiance * area; }
};

// A camera node: glTF's perspective or orthographic projection. Both follow the image's aspect
// ratio, as glTF viewers do, so only the vertical extent is kept.
struct Camera {
    enum class Projection { Perspective, Orthographic };
    std::string name;            // the node's name, else the glTF camera's
    mat4 camera_to_world{1.0f};  // looks along -Z, +Y up
    Projection projection = Projection::Perspective;
    float yfov = 0.8f;           // perspective: vertical field of view, radians
    float ymag = 1.0f;           // orthographic: half the image height, world units
};

// A mesh's optional per-vertex attributes: each empty or one per position.
struct VertexAttributes {
    std::vector<vec3> normals;
    std::vector<vec2> uvs;
    std::vector<vec4> colors;
    std::vector<vec4> tangents;      // TANGENT: xyz, w = the bitangent's sign
    std::vector<vec2> texcoords[2];  // raw TEXCOORD_0 and TEXCOORD_1 (uvs: the base colour's, mapped)
};

// The interaction at a ray hit, with normals flipped to the side the ray came from.
struct SurfaceHit {
    vec3 position{0.0f};
    vec3 geometric_normal{0.0f};
    vec3 shading_normal{0.0f};  // interpolated, and with --materials gltf bent by the normal map
    Color albedo{0.0f};         // the base colour (texture and vertex colour applied): Lambertian readers' rho
    Brdf brdf;                  // everything the material says at this point (lambertian_brdf(albedo) with --materials lambert)
    Color emission{0.0f};       // Le towards the ray origin (zero on back faces)
    uint32_t triangle = 0;
};

struct Scene {
    std::string name;
    // Flattened world-space geometry; triangles are wound counter-clockwise seen from their front.
    std::vector<vec3> positions;
    std::vector<vec3> normals;  // per vertex, used where triangle_smooth is set
    std::vector<vec2> uvs;      // per vertex, of the material's base colour texture (zero where the mesh has none)
    std::vector<vec4> colors;   // per vertex, COLOR_0 (white where the mesh has none)
    // Per vertex, raw TEXCOORD_0 and TEXCOORD_1 (zero where the mesh has none), for the textures but
    // the base colour's, and TANGENT (zero where the mesh has none: tangents then come from the uvs).
    std::vector<vec2> texcoords[2];
    std::vector<vec4> tangents;
    std::vector<glm::uvec3> triangles;
    std::vector<uint32_t> triangle_material;
    std::vector<uint8_t> triangle_smooth;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<AreaLight> area_lights;
    std::vector<PunctualLight> punctual_lights;
    std::vector<DirectionalLight> directional_lights;
    std::vector<Camera> cameras;  // in the order of the scene's camera nodes
    std::optional<glm::ivec2> image_size;  // from the scene's extras.image_size
    // How surface_at reads the materials (--materials): lambert is the reading before glTF materials
    // (albedo = base colour, bilinear textures, no normal, metallic-roughness or emissive maps), kept
    // so that older results reproduce, and the default of scenes built in code; the pipeline sets it.
    MaterialModel material_model = MaterialModel::Lambert;

    // Appends a triangle mesh (world space); returns the index of its first triangle.
    uint32_t add_mesh(const std::vector<vec3>& positions, const std::vector<glm::uvec3>& triangles,
                      uint32_t material, const VertexAttributes& attributes = {});
    uint32_t add_material(const Material& material);
    // Groups emissive triangles into area lights (one per emissive mesh run) and checks the scene.
    // Call once, after every mesh and light is added.
    void finalize();

    Bounds bounds() const;           // of the geometry and the punctual lights
    Bounds geometry_bounds() const;  // of the triangles' vertices
    float triangle_area(uint32_t t) const;
    // The index, in the order added, of the mesh triangle t belongs to.
    uint32_t mesh_of(uint32_t t) const;
    vec3 triangle_normal(uint32_t t) const;  // unit, front side
    // Fills the interaction at barycentrics (u, v) of triangle t, hit along direction dir.
    SurfaceHit surface_at(uint32_t t, float u, float v, const vec3& dir) const;
    // Whether triangle t can have holes (its material is alpha-tested).
    bool alpha_tested(uint32_t t) const { return materials[triangle_material[t]].alpha_cutoff.has_value(); }
    // Le of triangle t's front face at barycentrics (u, v): its material's emission, with
    // --materials gltf times its emissive texture.
    Color emitted(uint32_t t, float u, float v) const;
    // A material texture at barycentrics (u, v) of triangle t, filtered as --materials says; none: white.
    vec4 sample(const TextureRef& ref, uint32_t t, float u, float v) const;
    // Whether barycentrics (u, v) of triangle t fall in a hole of its alpha mask.
    bool cut_out(uint32_t t, float u, float v) const;
    bool has_lights() const { return !area_lights.empty() || !punctual_lights.empty() || !directional_lights.empty(); }

private:
    std::vector<uint32_t> mesh_starts_;  // first triangle of every added mesh
};

}  // namespace mrcs
