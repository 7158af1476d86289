// Small scenes built in code for the tests.
#pragma once

#include "mrcs/scene.h"

#include <string>

namespace mrcs::test {

// Two triangles over corner + [0,1]^2 (u, v), front face along u x v.
inline void add_quad(Scene& scene, vec3 corner, vec3 u, vec3 v, uint32_t material) {
    scene.add_mesh({corner, corner + u, corner + u + v, corner + v}, {{0, 1, 2}, {0, 2, 3}}, material);
}

// A closed cube [-1,1]^3 of albedo rho with a small area light of radiance le facing down
// from y = 0.9 (its back is black so it reflects nothing).
inline Scene closed_box(float rho, Color le) {
    Scene s;
    const uint32_t wall = s.add_material(Material{"wall", Color(rho), -1, Color(0.0f)});
    const uint32_t light = s.add_material(Material{"light", Color(rho), -1, le});
    const float a = 1.0f;
    add_quad(s, {-a, -a, -a}, {0, 0, 2 * a}, {2 * a, 0, 0}, wall);  // floor
    add_quad(s, {-a, a, -a}, {2 * a, 0, 0}, {0, 0, 2 * a}, wall);   // ceiling
    add_quad(s, {-a, -a, -a}, {2 * a, 0, 0}, {0, 2 * a, 0}, wall);  // back
    add_quad(s, {-a, -a, a}, {0, 2 * a, 0}, {2 * a, 0, 0}, wall);   // front
    add_quad(s, {-a, -a, -a}, {0, 2 * a, 0}, {0, 0, 2 * a}, wall);  // left
    add_quad(s, {a, -a, -a}, {0, 0, 2 * a}, {0, 2 * a, 0}, wall);   // right
    add_quad(s, {-0.2f, 0.9f, -0.2f}, {0.4f, 0, 0}, {0, 0, 0.4f}, light);
    Camera c;
    c.camera_to_world = mat4(1.0f);
    c.camera_to_world[3] = vec4(0, 0, 0.9f, 1);
    s.cameras.push_back(c);
    s.finalize();
    return s;
}

// A large plane y = 0 of albedo rho seen from straight above, lit by nothing of its own.
inline Scene plane(float rho) {
    Scene s;
    const uint32_t m = s.add_material(Material{"plane", Color(rho), -1, Color(0.0f)});
    add_quad(s, {-50, 0, 50}, {100, 0, 0}, {0, 0, -100}, m);
    Camera c;
    // Looks down -y: camera -Z maps to world -Y.
    c.camera_to_world = mat4(vec4(1, 0, 0, 0), vec4(0, 0, -1, 0), vec4(0, 1, 0, 0), vec4(0, 3, 0, 1));
    c.yfov = 1.2f;
    s.cameras.push_back(c);
    s.finalize();
    return s;
}

inline std::string scene_path(const std::string& name) { return std::string(MRCS_SCENES_DIR) + "/" + name + ".gltf"; }

}  // namespace mrcs::test
