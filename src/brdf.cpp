#include "mrcs/brdf.h"

#include "mrcs/sampling.h"

#include <array>

namespace mrcs {

namespace ggx {

float distribution(float alpha, float cos_h, float sin2_h) {
    if (cos_h <= 0.0f) return 0.0f;
    const float a2 = alpha * alpha;
    const float d = a2 * cos_h * cos_h + sin2_h;  // = cos^2 (a^2 - 1) + 1, without its cancellation
    return a2 / (kPi * d * d);
}

float visibility(float alpha, float cos_o, float cos_i) {
    const float a2 = alpha * alpha;
    const float o = cos_o * std::sqrt(a2 + (1.0f - a2) * cos_i * cos_i);
    const float i = cos_i * std::sqrt(a2 + (1.0f - a2) * cos_o * cos_o);
    return 0.5f / (o + i);
}

float masking(float alpha, float cos_v) {
    const float a2 = alpha * alpha;
    return 2.0f * cos_v / (cos_v + std::sqrt(a2 + (1.0f - a2) * cos_v * cos_v));
}

float schlick_weight(float cos_vh) {
    const float m = glm::clamp(1.0f - std::abs(cos_vh), 0.0f, 1.0f);
    const float m2 = m * m;
    return m2 * m2 * m;
}

}  // namespace ggx

namespace {

constexpr float kDielectricF0 = 0.04f;  // ior 1.5

// Coordinates of a world direction in the frame around n (n is +z).
vec3 to_local(const Frame& f, const vec3& w) { return vec3(glm::dot(w, f.t), glm::dot(w, f.b), glm::dot(w, f.n)); }

// A GGX visible normal for the local view direction v (v.z > 0), Heitz 2018, "Sampling the GGX
// Distribution of Visible Normals", listing 1 (isotropic).
vec3 sample_visible_normal(const vec3& v, float alpha, vec2 u) {
    const vec3 vh = glm::normalize(vec3(alpha * v.x, alpha * v.y, v.z));
    const float len2 = vh.x * vh.x + vh.y * vh.y;
    const vec3 t1 = len2 > 0.0f ? vec3(-vh.y, vh.x, 0.0f) / std::sqrt(len2) : vec3(1.0f, 0.0f, 0.0f);
    const vec3 t2 = glm::cross(vh, t1);
    const float r = std::sqrt(u.x), phi = 2.0f * kPi * u.y;
    const float p1 = r * std::cos(phi);
    const float s = 0.5f * (1.0f + vh.z);
    const float p2 = (1.0f - s) * std::sqrt(glm::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
    const vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(glm::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * vh;
    return glm::normalize(vec3(alpha * nh.x, alpha * nh.y, glm::max(0.0f, nh.z)));
}

// The density of reflected directions the visible normals give: G1(v) D(h) / (4 cos_o).
float visible_normal_pdf(float alpha, float cos_o, float cos_h, float sin2_h) {
    return ggx::masking(alpha, cos_o) * ggx::distribution(alpha, cos_h, sin2_h) / (4.0f * cos_o);
}

// Directional albedos of the pieces the glTF BRDF is linear in, tabulated over cos(n, wo) and roughness:
//   specular[0] = int D V cos_i dwi, specular[1] = int w D V cos_i dwi (w Schlick's weight of |v.h|),
//   diffuse = int w cos_i / pi dwi (of cos_o alone).
// Integrated once, by stratified visible normals (specular) and cosine directions (diffuse), whose
// weights G2/G1 and w are smooth. The visible normals' first coordinate is warped, u = 1 - (1 - s)^3,
// so that the strata resolve GGX's long tail (the share reflected below the horizon, 0.4% at
// roughness 0.25); the nodes lie at cos = t^2, denser at grazing views where the albedo falls fastest.
class AlbedoTable {
public:
    static constexpr int kNodes = 32, kRadial = 64, kAngular = 16, kDiffuse = 32;

    AlbedoTable() {
        for (int i = 0; i < kNodes; ++i) {
            const float cos_o = node_cos(i);
            const vec3 v(std::sqrt(glm::max(0.0f, 1.0f - cos_o * cos_o)), 0.0f, cos_o);
            double wd = 0.0;
            for (int a = 0; a < kDiffuse; ++a)
                for (int b = 0; b < kDiffuse; ++b) {
                    const vec3 l = sample_cosine_hemisphere((a + 0.5f) / kDiffuse, (b + 0.5f) / kDiffuse);
                    wd += ggx::schlick_weight(glm::dot(v, glm::normalize(v + l)));
                }
            diffuse_[i] = static_cast<float>(wd / (kDiffuse * kDiffuse));
            for (int j = 0; j < kNodes; ++j) {
                const float alpha = glm::max(node_roughness(j) * node_roughness(j), Brdf::kMinAlpha);
                double s0 = 0.0, s1 = 0.0;
                for (int a = 0; a < kRadial; ++a) {
                    const double s = (a + 0.5) / kRadial, du_ds = 3.0 * (1.0 - s) * (1.0 - s);
                    const float u = static_cast<float>(1.0 - (1.0 - s) * (1.0 - s) * (1.0 - s));
                    for (int b = 0; b < kAngular; ++b) {
                        const vec3 h = sample_visible_normal(v, alpha, vec2(u, (b + 0.5f) / kAngular));
                        const float vh = glm::dot(v, h);
                        const vec3 l = 2.0f * vh * h - v;
                        if (l.z <= 0.0f) continue;
                        // f cos / pdf = 4 V cos_o cos_i / G1(v) = G2 / G1.
                        const double g = du_ds * 4.0f * ggx::visibility(alpha, cos_o, l.z) * cos_o * l.z / ggx::masking(alpha, cos_o);
                        s0 += g;
                        s1 += g * ggx::schlick_weight(vh);
                    }
                }
                specular_[0][i][j] = static_cast<float>(s0 / (kRadial * kAngular));
                specular_[1][i][j] = static_cast<float>(s1 / (kRadial * kAngular));
            }
        }
    }

    // Linear in sqrt(cos_o) and roughness between the nodes.
    void lookup(float cos_o, float roughness, float& s0, float& s1, float& wd) const {
        const float x = std::sqrt(glm::clamp(cos_o, 0.0f, 1.0f)) * (kNodes - 1), y = glm::clamp(roughness, 0.0f, 1.0f) * (kNodes - 1);
        const int i = glm::min(static_cast<int>(x), kNodes - 2), j = glm::min(static_cast<int>(y), kNodes - 2);
        const float fx = x - i, fy = y - j;
        auto bilinear = [&](const Grid& g) {
            return (1 - fx) * ((1 - fy) * g[i][j] + fy * g[i][j + 1]) + fx * ((1 - fy) * g[i + 1][j] + fy * g[i + 1][j + 1]);
        };
        s0 = bilinear(specular_[0]);
        s1 = bilinear(specular_[1]);
        wd = (1 - fx) * diffuse_[i] + fx * diffuse_[i + 1];
    }

private:
    using Grid = std::array<std::array<float, kNodes>, kNodes>;
    // The first node stands for grazing view, where the integrands' limit is approached.
    static float node_cos(int i) {
        const float t = static_cast<float>(i) / (kNodes - 1);
        return glm::max(t * t, 1e-4f);
    }
    static float node_roughness(int j) { return static_cast<float>(j) / (kNodes - 1); }
    std::array<Grid, 2> specular_;
    std::array<float, kNodes> diffuse_;
};

const AlbedoTable& albedo_table() {
    static const AlbedoTable table;
    return table;
}

}  // namespace

float Brdf::alpha() const { return glm::max(roughness * roughness, kMinAlpha); }

Color Brdf::eval(const vec3& n, const vec3& wo, const vec3& wi) const {
    const float cos_o = glm::dot(n, wo), cos_i = glm::dot(n, wi);
    if (cos_o <= 0.0f || cos_i <= 0.0f) return Color(0.0f);
    if (lambert) return base_color * kInvPi;
    const vec3 h = glm::normalize(wo + wi);
    const vec3 nxh = glm::cross(n, h);
    const float a = alpha();
    const float specular = ggx::distribution(a, glm::dot(n, h), glm::dot(nxh, nxh)) * ggx::visibility(a, cos_o, cos_i);
    const float w = ggx::schlick_weight(glm::dot(wo, h));
    // Appendix B: dielectric = mix(diffuse, specular, F(0.04)), metal = specular x F(base colour),
    // material = mix(dielectric, metal, metallic).
    const float f_dielectric = kDielectricF0 + (1.0f - kDielectricF0) * w;
    const Color dielectric = (1.0f - f_dielectric) * base_color * kInvPi + Color(f_dielectric * specular);
    const Color metal = (base_color + (Color(1.0f) - base_color) * w) * specular;
    return (1.0f - metallic) * dielectric + metallic * metal;
}

float Brdf::specular_probability(float cos_o) const {
    // The lobes' weights with Fresnel at the normal's half-vector (|v.h| = cos_o).
    const float w = ggx::schlick_weight(cos_o);
    const float f_dielectric = kDielectricF0 + (1.0f - kDielectricF0) * w;
    const float metal = static_cast<float>(luminance(base_color + (Color(1.0f) - base_color) * w));
    const float specular = (1.0f - metallic) * f_dielectric + metallic * metal;
    const float diffuse = (1.0f - metallic) * (1.0f - f_dielectric) * static_cast<float>(luminance(base_color));
    return specular + diffuse > 0.0f ? specular / (specular + diffuse) : 1.0f;
}

std::optional<Brdf::Sample> Brdf::sample(const vec3& n, const vec3& wo, vec2 u, float u_lobe) const {
    const Frame frame(n);
    if (lambert) {
        // As mrcs sampled diffuse bounces before glTF materials: the cosine cancels f cos / pdf to the albedo.
        const vec3 wi = glm::normalize(frame.to_world(sample_cosine_hemisphere(u.x, u.y)));
        const float cos_i = glm::dot(n, wi);
        if (cos_i <= 0.0f || glm::dot(n, wo) <= 0.0f) return std::nullopt;
        return Sample{wi, base_color, cos_i * kInvPi};
    }
    const vec3 v = to_local(frame, wo);
    if (v.z <= 0.0f) return std::nullopt;
    vec3 wi;
    if (u_lobe < specular_probability(v.z)) {
        const vec3 h = sample_visible_normal(v, alpha(), u);
        wi = frame.to_world(2.0f * glm::dot(v, h) * h - v);
    } else {
        wi = frame.to_world(sample_cosine_hemisphere(u.x, u.y));
    }
    wi = glm::normalize(wi);
    const float p = pdf(n, wo, wi);
    if (glm::dot(n, wi) <= 0.0f || !(p > 0.0f)) return std::nullopt;
    return Sample{wi, eval(n, wo, wi) * (glm::dot(n, wi) / p), p};
}

float Brdf::pdf(const vec3& n, const vec3& wo, const vec3& wi) const {
    const float cos_o = glm::dot(n, wo), cos_i = glm::dot(n, wi);
    if (cos_o <= 0.0f || cos_i <= 0.0f) return 0.0f;
    if (lambert) return cos_i * kInvPi;
    const vec3 h = glm::normalize(wo + wi);
    const vec3 nxh = glm::cross(n, h);
    const float p_specular = specular_probability(cos_o);
    return p_specular * visible_normal_pdf(alpha(), cos_o, glm::dot(n, h), glm::dot(nxh, nxh)) +
           (1.0f - p_specular) * cos_i * kInvPi;
}

Color Brdf::albedo(const vec3& n, const vec3& wo) const {
    const float cos_o = glm::dot(n, wo);
    if (cos_o <= 0.0f) return Color(0.0f);
    if (lambert) return base_color;
    float s0, s1, wd;
    albedo_table().lookup(cos_o, roughness, s0, s1, wd);
    const Color dielectric = base_color * ((1.0f - kDielectricF0) * (1.0f - wd)) + Color(kDielectricF0 * s0 + (1.0f - kDielectricF0) * s1);
    const Color metal = base_color * (s0 - s1) + Color(s1);
    return (1.0f - metallic) * dielectric + metallic * metal;
}

}  // namespace mrcs
