#include "mrcs/camera.h"

namespace mrcs {

PinholeCamera::PinholeCamera(const Camera& camera, int width, int height)
    : width_(width), height_(height) {
    const mat4& m = camera.camera_to_world;
    origin_ = vec3(m[3]);
    right_ = glm::normalize(vec3(m[0]));
    up_ = glm::normalize(vec3(m[1]));
    forward_ = -glm::normalize(vec3(m[2]));
    tan_half_y_ = std::tan(0.5f * camera.yfov);
    aspect_ = static_cast<float>(width) / static_cast<float>(height);
}

vec3 PinholeCamera::direction(float x, float y) const {
    const float sx = (2.0f * x / width_ - 1.0f) * tan_half_y_ * aspect_;
    const float sy = (1.0f - 2.0f * y / height_) * tan_half_y_;
    return glm::normalize(forward_ + sx * right_ + sy * up_);
}

std::optional<vec2> PinholeCamera::project(const vec3& p) const {
    const vec3 d = p - origin_;
    const float z = glm::dot(d, forward_);
    if (z <= 0.0f) return std::nullopt;
    const float sx = glm::dot(d, right_) / (z * tan_half_y_ * aspect_);
    const float sy = glm::dot(d, up_) / (z * tan_half_y_);
    return vec2((sx + 1.0f) * 0.5f * width_, (1.0f - sy) * 0.5f * height_);
}

}  // namespace mrcs
