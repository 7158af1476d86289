#include "mrcs/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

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

std::string trimmed(const std::string& s) {
    const size_t first = s.find_first_not_of(" \t"), last = s.find_last_not_of(" \t");
    return first == std::string::npos ? "" : s.substr(first, last - first + 1);
}

// A finite number, the whole of `text`.
std::optional<double> number(const std::string& text) {
    const std::string t = trimmed(text);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

// X,Y,Z as three finite numbers.
std::optional<vec3> point(const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
    if (parts.size() != 3) return std::nullopt;
    vec3 p(0.0f);
    for (int k = 0; k < 3; ++k) {
        const std::optional<double> v = number(parts[k]);
        p[k] = static_cast<float>(v.value_or(NAN));
        if (!std::isfinite(p[k])) return std::nullopt;
    }
    return p;
}

// The look-at camera of `text`, or what is wrong with it.
std::optional<Camera> read_look_at(const std::string& text, std::string& error) {
    std::optional<vec3> eye, target, up;
    std::optional<double> fov;
    const auto fail = [&](const std::string& what) {
        error = what;
        return std::optional<Camera>();
    };
    std::stringstream in(text);
    for (std::string field; std::getline(in, field, ';');) {
        const size_t equals = field.find('=');
        const std::string key = trimmed(field.substr(0, equals)), value = equals == std::string::npos ? "" : field.substr(equals + 1);
        if (key == "fov") {
            if (fov) return fail("fov given twice");
            fov = number(value);
            if (!fov || *fov <= 0.0 || *fov >= 180.0)
                return fail("fov '" + trimmed(value) + "' is not a number of degrees in (0, 180)");
            continue;
        }
        std::optional<vec3>* slot = key == "eye" ? &eye : key == "target" ? &target : key == "up" ? &up : nullptr;
        if (!slot) return fail("unknown field '" + key + "' (eye, target, up, fov)");
        if (*slot) return fail(key + " given twice");
        *slot = point(value);
        if (!*slot) return fail(key + " '" + trimmed(value) + "' is not three numbers X,Y,Z");
    }
    if (!eye || !target) return fail("eye=X,Y,Z and target=X,Y,Z are both needed");
    const vec3 forward = *target - *eye;
    if (glm::length(forward) <= 0.0f) return fail("eye and target are the same point");
    const vec3 f = glm::normalize(forward), up_hint = up.value_or(vec3(0, 1, 0)), right = glm::cross(f, up_hint);
    if (glm::length(right) <= 1e-6f * glm::length(up_hint)) return fail("up is zero or along the view direction");
    Camera c;
    c.name = "look-at";
    c.yfov = static_cast<float>(fov.value_or(45.0) * (3.14159265358979323846 / 180.0));
    const vec3 r = glm::normalize(right), u = glm::cross(r, f);
    c.camera_to_world[0] = vec4(r, 0.0f);
    c.camera_to_world[1] = vec4(u, 0.0f);
    c.camera_to_world[2] = vec4(-f, 0.0f);
    c.camera_to_world[3] = vec4(*eye, 1.0f);
    return c;
}

bool is_look_at(const std::string& text) { return text.find('=') != std::string::npos; }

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

std::optional<Camera> parse_look_at(const std::string& text) {
    if (!is_look_at(text)) return std::nullopt;
    std::string error;
    std::optional<Camera> c = read_look_at(text, error);
    if (!c) throw Error("--camera '" + text + "': " + error);
    return c;
}

FlagCheck camera_check() {
    return {[](std::string& value) -> std::string {
                std::string error;
                if (is_look_at(value) && !read_look_at(value, error)) return "'" + value + "': " + error;
                return "";
            },
            "INDEX|NAME|eye=X,Y,Z;target=X,Y,Z[;up=X,Y,Z][;fov=DEG]"};
}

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
