#include "mrcs/scene.h"

#include <algorithm>

namespace mrcs {

namespace {

float wrap_coordinate(float x, Texture::Wrap wrap) {
    switch (wrap) {
    case Texture::Wrap::Clamp: return glm::clamp(x, 0.0f, 1.0f);
    case Texture::Wrap::Mirror: {
        float m = x - 2.0f * std::floor(x * 0.5f);
        return m > 1.0f ? 2.0f - m : m;
    }
    case Texture::Wrap::Repeat: break;
    }
    return x - std::floor(x);
}

// A per-vertex attribute of triangle i at barycentrics (u, v); exact where the three are equal
// (white vertex colours leave the albedo untouched).
template <class T>
T interpolate(const std::vector<T>& attribute, const glm::uvec3& i, float u, float v) {
    const T& a = attribute[i.x];
    return a + u * (attribute[i.y] - a) + v * (attribute[i.z] - a);
}

}  // namespace

vec4 Texture::sample(vec2 uv, Filter with) const {
    if (width <= 0 || height <= 0) return vec4(1.0f);
    if (with == Filter::Nearest) {
        const int i = glm::clamp(static_cast<int>(std::floor(wrap_coordinate(uv.x, wrap_s) * width)), 0, width - 1);
        const int j = glm::clamp(static_cast<int>(std::floor(wrap_coordinate(uv.y, wrap_t) * height)), 0, height - 1);
        return texels[static_cast<size_t>(j) * width + i];
    }
    float x = wrap_coordinate(uv.x, wrap_s) * width - 0.5f;
    float y = wrap_coordinate(uv.y, wrap_t) * height - 0.5f;
    int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    float fx = x - x0, fy = y - y0;
    // Neighbours past the edge wrap around for Repeat and stay at the edge otherwise.
    auto index = [](int i, int n, Wrap wrap) { return wrap == Wrap::Repeat ? (i % n + n) % n : glm::clamp(i, 0, n - 1); };
    auto texel = [&](int i, int j) {
        return texels[static_cast<size_t>(index(j, height, wrap_t)) * width + index(i, width, wrap_s)];
    };
    return (1 - fy) * ((1 - fx) * texel(x0, y0) + fx * texel(x0 + 1, y0)) +
           fy * ((1 - fx) * texel(x0, y0 + 1) + fx * texel(x0 + 1, y0 + 1));
}

Color PunctualLight::intensity_towards(const vec3& w) const {
    if (type == Type::Point) return intensity;
    float cd = glm::dot(direction, w);
    float scale = 1.0f / glm::max(0.001f, cos_inner - cos_outer);
    float a = glm::clamp((cd - cos_outer) * scale, 0.0f, 1.0f);
    return intensity * (a * a);
}

Color PunctualLight::power() const {
    if (type == Type::Point) return 4.0f * kPi * intensity;
    // The falloff (clamp((cos - cos_outer) / ramp, 0, 1))^2 over cos in [-1, 1], times 2 pi: its
    // quadratic ramp from cos_outer to full_from, then 1 up to the axis.
    const float ramp = glm::max(0.001f, cos_inner - cos_outer), full_from = glm::min(1.0f, cos_outer + ramp);
    const float rising = (full_from - cos_outer) / ramp;
    const float integral = ramp * rising * rising * rising / 3.0f + (1.0f - full_from);
    return 2.0f * kPi * integral * intensity;
}

uint32_t Scene::add_material(const Material& material) {
    materials.push_back(material);
    return static_cast<uint32_t>(materials.size() - 1);
}

uint32_t Scene::add_mesh(const std::vector<vec3>& mesh_positions, const std::vector<glm::uvec3>& mesh_triangles,
                         uint32_t material, const VertexAttributes& attributes) {
    const uint32_t base = static_cast<uint32_t>(positions.size());
    const uint32_t first = static_cast<uint32_t>(triangles.size());
    const size_t n = mesh_positions.size();
    const bool smooth = attributes.normals.size() == n;
    for (size_t i = 0; i < n; ++i) {
        positions.push_back(mesh_positions[i]);
        normals.push_back(smooth ? glm::normalize(attributes.normals[i]) : vec3(0.0f));
        uvs.push_back(attributes.uvs.size() == n ? attributes.uvs[i] : vec2(0.0f));
        colors.push_back(attributes.colors.size() == n ? attributes.colors[i] : vec4(1.0f));
        for (int set = 0; set < 2; ++set)
            texcoords[set].push_back(attributes.texcoords[set].size() == n ? attributes.texcoords[set][i] : vec2(0.0f));
        tangents.push_back(attributes.tangents.size() == n ? attributes.tangents[i] : vec4(0.0f));
    }
    for (const glm::uvec3& t : mesh_triangles) {
        triangles.push_back(t + glm::uvec3(base));
        triangle_material.push_back(material);
        triangle_smooth.push_back(smooth ? 1 : 0);
    }
    mesh_starts_.push_back(first);
    return first;
}

void Scene::finalize() {
    area_lights.clear();
    mesh_starts_.push_back(static_cast<uint32_t>(triangles.size()));
    for (size_t m = 0; m + 1 < mesh_starts_.size(); ++m) {
        AreaLight light;
        for (uint32_t t = mesh_starts_[m]; t < mesh_starts_[m + 1]; ++t) {
            const Material& mat = materials[triangle_material[t]];
            if (is_black(mat.emission) || triangle_area(t) <= 0.0f) continue;
            light.radiance = mat.emission;
            light.triangles.push_back(t);
            light.area += triangle_area(t);
        }
        if (!light.triangles.empty()) area_lights.push_back(std::move(light));
    }
    mesh_starts_.pop_back();
}

Bounds Scene::geometry_bounds() const {
    Bounds b;
    for (const vec3& p : positions) b.extend(p);
    return b;
}

Bounds Scene::bounds() const {
    Bounds b = geometry_bounds();
    for (const PunctualLight& l : punctual_lights) b.extend(l.position);
    return b;
}

float Scene::triangle_area(uint32_t t) const {
    const glm::uvec3& i = triangles[t];
    return 0.5f * glm::length(glm::cross(positions[i.y] - positions[i.x], positions[i.z] - positions[i.x]));
}

vec3 Scene::triangle_normal(uint32_t t) const {
    const glm::uvec3& i = triangles[t];
    vec3 n = glm::cross(positions[i.y] - positions[i.x], positions[i.z] - positions[i.x]);
    float len = glm::length(n);
    return len > 0.0f ? n / len : vec3(0.0f, 0.0f, 1.0f);
}

uint32_t Scene::mesh_of(uint32_t t) const {
    return static_cast<uint32_t>(std::upper_bound(mesh_starts_.begin(), mesh_starts_.end(), t) - mesh_starts_.begin()) - 1;
}

vec4 Scene::sample(const TextureRef& ref, uint32_t t, float u, float v) const {
    if (ref.texture < 0) return vec4(1.0f);
    const vec2 uv = ref.linear * interpolate(texcoords[ref.set], triangles[t], u, v) + ref.offset;
    return textures[ref.texture].sample(uv);
}

namespace {

// The normal map's direction at a hit about the front-side normal n (glTF's tangent space: the
// tangent along +u, the bitangent n x tangent times TANGENT.w; without TANGENT, the triangle's
// dP/du, as the glTF sample viewer generates it).
vec3 mapped_normal(const Scene& scene, const Material& mat, uint32_t t, float u, float v, const vec3& n) {
    const vec4 texel = scene.sample(mat.normal, t, u, v);
    vec3 m = vec3(texel) * 2.0f - vec3(1.0f);
    m = vec3(m.x * mat.normal_scale, m.y * mat.normal_scale, m.z);
    const glm::uvec3& i = scene.triangles[t];
    vec3 tangent = vec3(interpolate(scene.tangents, i, u, v));
    float sign = scene.tangents[i.x].w < 0.0f ? -1.0f : 1.0f;
    if (glm::dot(tangent, tangent) <= 0.0f) {
        const std::vector<vec2>& uv = scene.texcoords[mat.normal.set];
        const vec3 e1 = scene.positions[i.y] - scene.positions[i.x], e2 = scene.positions[i.z] - scene.positions[i.x];
        const vec2 d1 = uv[i.y] - uv[i.x], d2 = uv[i.z] - uv[i.x];
        const float det = d1.x * d2.y - d1.y * d2.x;
        if (det == 0.0f) return n;
        tangent = (e1 * d2.y - e2 * d1.y) / det;
        sign = 1.0f;
    }
    tangent -= n * glm::dot(n, tangent);
    const float len = glm::length(tangent);
    if (!(len > 0.0f)) return n;
    tangent /= len;
    const vec3 bitangent = sign * glm::cross(n, tangent);
    const vec3 w = m.x * tangent + m.y * bitangent + m.z * n;
    const float wl = glm::length(w);
    return wl > 0.0f ? w / wl : n;
}

}  // namespace

SurfaceHit Scene::surface_at(uint32_t t, float u, float v, const vec3& dir) const {
    const glm::uvec3& i = triangles[t];
    const float w = 1.0f - u - v;
    const bool gltf = material_model == MaterialModel::Gltf;
    const Material& mat = materials[triangle_material[t]];
    SurfaceHit hit;
    hit.triangle = t;
    hit.position = w * positions[i.x] + u * positions[i.y] + v * positions[i.z];
    const vec3 front = triangle_normal(t);
    const bool front_facing = glm::dot(front, dir) < 0.0f;
    hit.geometric_normal = front_facing ? front : -front;
    vec3 s = front;
    if (triangle_smooth[t]) {
        const vec3 smooth = w * normals[i.x] + u * normals[i.y] + v * normals[i.z];
        const float len = glm::length(smooth);
        if (len > 0.0f) s = smooth / len;
    }
    if (gltf && mat.normal.texture >= 0) s = mapped_normal(*this, mat, t, u, v, s);
    // Shading normals follow the geometric side the ray sees.
    hit.shading_normal = glm::dot(s, hit.geometric_normal) < 0.0f ? -s : s;
    const Texture::Filter lambert_filter = Texture::Filter::Linear;  // what mrcs filtered with before glTF materials
    hit.albedo = mat.base_color * Color(interpolate(colors, i, u, v));
    if (mat.texture >= 0) {
        const Texture& tex = textures[mat.texture];
        hit.albedo *= Color(tex.sample(interpolate(uvs, i, u, v), gltf ? tex.filter : lambert_filter));
    }
    hit.emission = front_facing ? emitted(t, u, v) : Color(0.0f);
    if (!gltf) {
        hit.brdf = lambertian_brdf(hit.albedo);
        return hit;
    }
    const vec4 mr = sample(mat.metallic_roughness, t, u, v);
    hit.brdf.base_color = hit.albedo;
    hit.brdf.metallic = glm::clamp(mat.metallic * mr.b, 0.0f, 1.0f);
    hit.brdf.roughness = glm::clamp(mat.roughness * mr.g, 0.0f, 1.0f);
    return hit;
}

Color Scene::emitted(uint32_t t, float u, float v) const {
    const Material& mat = materials[triangle_material[t]];
    if (material_model == MaterialModel::Lambert || mat.emissive.texture < 0) return mat.emission;
    return mat.emission * Color(sample(mat.emissive, t, u, v));
}

bool Scene::cut_out(uint32_t t, float u, float v) const {
    const Material& mat = materials[triangle_material[t]];
    if (!mat.alpha_cutoff) return false;
    const glm::uvec3& i = triangles[t];
    float alpha = mat.alpha * interpolate(colors, i, u, v).a;
    if (mat.texture >= 0) {
        const Texture& tex = textures[mat.texture];
        alpha *= tex.sample(interpolate(uvs, i, u, v), material_model == MaterialModel::Gltf ? tex.filter : Texture::Filter::Linear).a;
    }
    return alpha < *mat.alpha_cutoff;
}

}  // namespace mrcs
