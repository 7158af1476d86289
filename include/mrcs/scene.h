// The scene as mrcs sees it: world-space triangles with Lambertian materials, area and
// punctual lights and perspective cameras. Built by the glTF loader or by hand in tests.
#pragma once

#include "mrcs/common.h"

#include <optional>
#include <string>
#include <vector>

namespace mrcs {

// An sRGB-decoded RGB texture, sampled bilinearly with glTF's wrap modes.
struct Texture {
    enum class Wrap { Repeat, Clamp, Mirror };
    int width = 0, height = 0;
    std::vector<Color> texels;  // linear RGB, row-major, top row first (glTF's uv origin)
    Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
    Color sample(vec2 uv) const;
};

struct Material {
    std::string name;
    Color base_color{0.8f};   // baseColorFactor.rgb
    int texture = -1;         // baseColorTexture, index into Scene::textures
    Color emission{0.0f};     // emissiveFactor x emissive_strength: radiance Le of the front face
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
};

// One emissive primitive: its front faces (counter-clockwise) radiate Le.
struct AreaLight {
    std::vector<uint32_t> triangles;
    Color radiance{0.0f};
    float area = 0.0f;
};

struct Camera {
    std::string name;
    mat4 camera_to_world{1.0f};  // looks along -Z, +Y up
    float yfov = 0.8f;           // radians
    bool placed = true;          // false when no node of the default scene uses it
};

// The interaction at a ray hit, with normals flipped to the side the ray came from.
struct SurfaceHit {
    vec3 position{0.0f};
    vec3 geometric_normal{0.0f};
    vec3 shading_normal{0.0f};
    Color albedo{0.0f};
    Color emission{0.0f};  // Le towards the ray origin (zero on back faces)
    uint32_t triangle = 0;
};

struct Scene {
    std::string name;
    // Flattened world-space geometry; triangles are wound counter-clockwise seen from their front.
    std::vector<vec3> positions;
    std::vector<vec3> normals;  // per vertex, used where triangle_smooth is set
    std::vector<vec2> uvs;      // per vertex (zero where the mesh has none)
    std::vector<glm::uvec3> triangles;
    std::vector<uint32_t> triangle_material;
    std::vector<uint8_t> triangle_smooth;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<AreaLight> area_lights;
    std::vector<PunctualLight> punctual_lights;
    std::vector<Camera> cameras;
    std::optional<glm::ivec2> image_size;  // from the scene's extras.image_size

    // Appends a triangle mesh (world space); returns the index of its first triangle.
    uint32_t add_mesh(const std::vector<vec3>& positions, const std::vector<glm::uvec3>& triangles,
                      uint32_t material, const std::vector<vec3>& normals = {},
                      const std::vector<vec2>& uvs = {});
    uint32_t add_material(const Material& material);
    // Groups emissive triangles into area lights (one per emissive mesh run) and checks the scene.
    // Call once, after every mesh and light is added.
    void finalize();

    Bounds bounds() const;
    float triangle_area(uint32_t t) const;
    vec3 triangle_normal(uint32_t t) const;  // unit, front side
    // Fills the interaction at barycentrics (u, v) of triangle t, hit along direction dir.
    SurfaceHit surface_at(uint32_t t, float u, float v, const vec3& dir) const;
    bool has_lights() const { return !area_lights.empty() || !punctual_lights.empty(); }

private:
    std::vector<uint32_t> mesh_starts_;  // first triangle of every added mesh
};

}  // namespace mrcs
