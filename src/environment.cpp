#include "mrcs/environment.h"

#include "mrcs/image_io.h"
#include "mrcs/rng.h"

#include <algorithm>

namespace mrcs {

namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

}  // namespace

vec2 latlong_uv(const vec3& d) {
    float u = std::atan2(d.x, -d.z) / (2.0f * kPi);
    if (u < 0.0f) u += 1.0f;
    if (u >= 1.0f) u = 0.0f;  // u just below 0 rounds up to 1
    return vec2(u, std::acos(glm::clamp(d.y, -1.0f, 1.0f)) * kInvPi);
}

vec3 latlong_direction(float u, float v) {
    const float phi = 2.0f * kPi * u, theta = kPi * v;
    const float s = std::sin(theta);
    return vec3(s * std::sin(phi), std::cos(theta), -s * std::cos(phi));
}

Environment Environment::constant(const Color& radiance) {
    Environment e;
    e.map_ = Image(1, 1, glm::max(radiance, Color(0.0f)));
    e.build_distribution();
    return e;
}

Environment Environment::from_map(Image map, float scale) {
    if (map.width < 1 || map.height < 1) throw Error("the environment map is empty");
    for (Color& c : map.pixels) {
        if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b))
            throw Error("the environment map has NaN or infinite pixels");
        c = glm::max(c * scale, Color(0.0f));  // no negative radiance
    }
    Environment e;
    e.map_ = std::move(map);
    e.build_distribution();
    return e;
}

Environment Environment::from_file(const std::string& path, float scale) {
    try {
        return from_map(read_image(path), scale);
    } catch (const Error& e) {
        const std::string what = e.what();
        throw Error(what.rfind(path, 0) == 0 ? what : path + ": " + what);
    }
}

Color Environment::radiance(const vec3& d) const {
    const vec2 uv = latlong_uv(d);
    const int w = map_.width, h = map_.height;
    // Continuous pixel coordinates with centres at half-integers.
    const float x = uv.x * w - 0.5f, y = glm::clamp(uv.y * h - 0.5f, 0.0f, static_cast<float>(h - 1));
    const float fx0 = std::floor(x), fy0 = std::floor(y);
    const float tx = x - fx0, ty = y - fy0;
    const int x0 = ((static_cast<int>(fx0) % w) + w) % w, x1 = (x0 + 1) % w;
    const int y0 = static_cast<int>(fy0), y1 = std::min(y0 + 1, h - 1);
    return (1 - ty) * ((1 - tx) * texel(x0, y0) + tx * texel(x1, y0)) + ty * ((1 - tx) * texel(x0, y1) + tx * texel(x1, y1));
}

// Weight of a pixel: the largest luminance the bilinear lookup can reach inside it (its 3 x 3
// neighbourhood), so every direction of non-zero radiance has a non-zero pdf, times its solid angle.
void Environment::build_distribution() {
    const int w = map_.width, h = map_.height;
    cdf_.assign(static_cast<size_t>(w) * h, 0.0);
    pixel_pdf_.assign(cdf_.size(), 0.0f);
    std::vector<double> weight(cdf_.size()), solid_angle(cdf_.size());
    for (int y = 0; y < h; ++y) {
        const double omega = kTwoPi / w * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
        for (int x = 0; x < w; ++x) {
            double reach = 0.0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    reach = std::max(reach, luminance(texel((x + dx + w) % w, std::clamp(y + dy, 0, h - 1))));
            const size_t p = static_cast<size_t>(y) * w + x;
            weight[p] = reach * omega;
            solid_angle[p] = omega;
        }
    }
    double total = 0.0;
    for (size_t p = 0; p < weight.size(); ++p) cdf_[p] = total += weight[p];
    if (!(total > 0.0)) return;  // a black sky: nothing to sample
    for (size_t p = 0; p < weight.size(); ++p) pixel_pdf_[p] = static_cast<float>(weight[p] / total / solid_angle[p]);
}

Environment::Sample Environment::sample(double u1, float u2) const {
    const int w = map_.width, h = map_.height;
    const double target = u1 * cdf_.back();
    const size_t p = std::min<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), target) - cdf_.begin(), cdf_.size() - 1);
    const double lo = p == 0 ? 0.0 : cdf_[p - 1];
    // The residual of u1 inside the pixel's share places the sample across the pixel in u.
    const float along = static_cast<float>(glm::clamp((target - lo) / (cdf_[p] - lo), 0.0, 1.0));
    const int x = static_cast<int>(p % w), y = static_cast<int>(p / w);
    // Uniform in cos(theta) across the row: uniform in solid angle inside the pixel.
    const float cos_top = std::cos(kPi * y / h), cos_bottom = std::cos(kPi * (y + 1) / h);
    const float cos_theta = cos_top + u2 * (cos_bottom - cos_top);
    const float sin_theta = std::sqrt(glm::max(0.0f, 1.0f - cos_theta * cos_theta));
    const float phi = 2.0f * kPi * (x + along) / w;
    return {vec3(sin_theta * std::sin(phi), cos_theta, -sin_theta * std::cos(phi)), pixel_pdf_[p]};
}

float Environment::pdf(const vec3& d) const {
    const vec2 uv = latlong_uv(d);
    const int x = std::min(static_cast<int>(uv.x * map_.width), map_.width - 1);
    const int y = std::min(static_cast<int>(uv.y * map_.height), map_.height - 1);
    return pixel_pdf_[static_cast<size_t>(y) * map_.width + x];
}

std::vector<DirectionalLight> sample_sky_suns(const Environment& sky, int count, uint64_t seed) {
    if (count < 1) throw Error("--env-lights must be at least 1");
    std::vector<DirectionalLight> suns;
    Rng rng(hash_key(seed, 0x5c75));
    // Latin hypercube: both coordinates stratified, the second in a shuffled order of strata.
    std::vector<int> second(count);
    for (int k = 0; k < count; ++k) second[k] = k;
    for (int k = count - 1; k > 0; --k) std::swap(second[k], second[rng.below(static_cast<uint32_t>(k + 1))]);
    for (int k = 0; k < count; ++k) {
        const double u1 = (k + rng.uniform_double()) / count;
        const float u2 = glm::min((second[k] + rng.uniform()) / count, 1.0f - 0x1p-24f);
        const Environment::Sample s = sky.sample(u1, u2);
        if (!(s.pdf > 0.0f)) continue;
        const Color radiance = sky.radiance(s.direction);
        if (is_black(radiance)) continue;
        suns.push_back({-s.direction, radiance / (static_cast<float>(count) * s.pdf)});
    }
    return suns;
}

}  // namespace mrcs
