// The scene as mrcs sees it: world-space triangles with Lambertian materials, area and
// punctual lights and cameras. Built by the glTF loader or by hand in tests.
#pragma once

#include "mrcs/brdf.h"
#include "mrcs/common.h"

#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// An RGBA texture (RGB sRGB-decoded, alpha linear), sampled bilinearly with glTF's wrap modes.
struct Texture {
    enum class Wrap { Repeat, Clamp, Mirror };
    int width = 0, height = 0;
    std::vector<vec4> texels;  // linear RGB and alpha, row-major, top row first (glTF's uv origin)
    Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
    vec4 sample(vec2 uv) const;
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
    // TEMPORARY (gather's stub until brdf's loader fields land): glossy = the glTF BRDF with these factors.
    bool glossy = false;
    float metallic = 0.0f, roughness = 1.0f;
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
};

// The interaction at a ray hit, with normals flipped to the side the ray came from.
struct SurfaceHit {
    vec3 position{0.0f};
    vec3 geometric_normal{0.0f};
    vec3 shading_normal{0.0f};
    Color albedo{0.0f};
    Brdf brdf;             // the material's BRDF there (TEMPORARY stub until brdf's)
    Color emission{0.0f};  // Le towards the ray origin (zero on back faces)
    uint32_t triangle = 0;
};

struct Scene {
    std::string name;
    // Flattened world-space geometry; triangles are wound counter-clockwise seen from their front.
    std::vector<vec3> positions;
    std::vector<vec3> normals;  // per vertex, used where triangle_smooth is set
    std::vector<vec2> uvs;      // per vertex, of the material's base colour texture (zero where the mesh has none)
    std::vector<vec4> colors;   // per vertex, COLOR_0 (white where the mesh has none)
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
    // Whether barycentrics (u, v) of triangle t fall in a hole of its alpha mask.
    bool cut_out(uint32_t t, float u, float v) const;
    bool has_lights() const { return !area_lights.empty() || !punctual_lights.empty() || !directional_lights.empty(); }

private:
    std::vector<uint32_t> mesh_starts_;  // first triangle of every added mesh
};

}  // namespace mrcs
