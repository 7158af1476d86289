#include "mrcs/camera.h"

#include <algorithm>

namespace mrcs {

ImageCamera::ImageCamera(const Camera& camera, int width, int height)
    : width_(width), height_(height), orthographic_(camera.projection == Camera::Projection::Orthographic) {
    const mat4& m = camera.camera_to_world;
    origin_ = vec3(m[3]);
    right_ = glm::normalize(vec3(m[0]));
    up_ = glm::normalize(vec3(m[1]));
    forward_ = -glm::normalize(vec3(m[2]));
    half_height_ = orthographic_ ? camera.ymag : std::tan(0.5f * camera.yfov);
    aspect_ = static_cast<float>(width) / static_cast<float>(height);
}

vec2 ImageCamera::screen(float x, float y) const {
    return vec2((2.0f * x / width_ - 1.0f) * half_height_ * aspect_, (1.0f - 2.0f * y / height_) * half_height_);
}

vec3 ImageCamera::origin(float x, float y) const {
    if (!orthographic_) return origin_;
    const vec2 s = screen(x, y);
    return origin_ + s.x * right_ + s.y * up_;
}

vec3 ImageCamera::direction(float x, float y) const {
    if (orthographic_) return forward_;
    const vec2 s = screen(x, y);
    return glm::normalize(forward_ + s.x * right_ + s.y * up_);
}

std::optional<vec2> ImageCamera::project(const vec3& p) const {
    const vec3 d = p - origin_;
    const float z = glm::dot(d, forward_);
    if (z <= 0.0f) return std::nullopt;
    const float depth = orthographic_ ? 1.0f : z;
    const float sx = glm::dot(d, right_) / (depth * half_height_ * aspect_);
    const float sy = glm::dot(d, up_) / (depth * half_height_);
    return vec2((sx + 1.0f) * 0.5f * width_, (1.0f - sy) * 0.5f * height_);
}

vec2 ImageCamera::direction_marker(const vec3& d) const {
    const float z = glm::dot(d, forward_);
    // A perspective camera sees a direction in front of it at a finite image point; otherwise only
    // the way it leans across the image plane is known.
    const float depth = !orthographic_ && z > 0.0f ? z : 1.0f;
    const float sx = glm::dot(d, right_) / (depth * half_height_ * aspect_), sy = glm::dot(d, up_) / (depth * half_height_);
    const vec2 centre(0.5f * width_, 0.5f * height_);
    const vec2 offset(sx * centre.x, -sy * centre.y);
    if (!orthographic_ && z > 0.0f && std::abs(sx) <= 1.0f && std::abs(sy) <= 1.0f) return centre + offset;
    if (std::abs(offset.x) + std::abs(offset.y) <= 0.0f) return centre;  // straight along the axis
    const float to_border = std::min(std::abs(offset.x) > 0.0f ? centre.x / std::abs(offset.x) : INFINITY,
                                     std::abs(offset.y) > 0.0f ? centre.y / std::abs(offset.y) : INFINITY);
    return glm::clamp(centre + to_border * offset, vec2(0.0f), vec2(width_ - 1.0f, height_ - 1.0f));
}

Camera framing_camera(const Bounds& bounds) {
    Camera c;
    c.name = "default";
    c.yfov = 0.8f;
    const vec3 centre = 0.5f * (bounds.lower + bounds.upper);
    const float radius = glm::max(0.5f * bounds.diagonal(), 1e-3f);
    c.camera_to_world[3] = vec4(centre + vec3(0.0f, 0.0f, radius / std::sin(0.5f * c.yfov)), 1.0f);
    return c;
}

namespace {

// "0 'front', 1 'top', ...": the first few, so that the message stays one short line.
std::string camera_list(const Scene& scene) {
    constexpr size_t kListed = 8;
    std::string list;
    for (size_t i = 0; i < std::min(scene.cameras.size(), kListed); ++i)
        list += (i ? ", " : "") + std::to_string(i) + " '" + scene.cameras[i].name + "'";
    if (scene.cameras.size() > kListed) list += ", ... (" + std::to_string(scene.cameras.size()) + " in all)";
    return list;
}

}  // namespace

const Camera& select_camera(const Scene& scene, const std::string& index_or_name, const std::string& path) {
    if (scene.cameras.empty()) throw Error(path + ": the scene has no camera");
    const bool is_index = !index_or_name.empty() && index_or_name.size() < 10 &&
                          std::all_of(index_or_name.begin(), index_or_name.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (is_index) {
        const size_t index = std::stoul(index_or_name);
        if (index < scene.cameras.size()) return scene.cameras[index];
        throw Error(path + ": --camera " + index_or_name + " out of range (cameras: " + camera_list(scene) + ")");
    }
    for (const Camera& c : scene.cameras)
        if (c.name == index_or_name) return c;
    throw Error(path + ": --camera '" + index_or_name + "': no camera of that name (cameras: " + camera_list(scene) + ")");
}

}  // namespace mrcs
