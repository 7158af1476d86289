#include "mrcs/compare.h"

#include "mrcs/image_io.h"

#include <algorithm>
#include <cmath>

namespace mrcs {

namespace {

void check_sizes(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error("images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) + " against " +
                    std::to_string(b.width) + "x" + std::to_string(b.height));
}

// The standard error of the mean of v, s / sqrt(n) (NaN below two values).
double standard_error(const std::vector<double>& v) {
    const double n = static_cast<double>(v.size());
    if (v.size() < 2) return NAN;
    double mean = 0.0, sq = 0.0;
    for (double x : v) mean += x / n;
    for (double x : v) sq += (x - mean) * (x - mean);
    return std::sqrt(sq / (n - 1.0) / n);
}

// Relative RMSE is sqrt(R), R = sum e_i / sum y_i a ratio estimator over the sample: by the delta
// method SE(R) ~ sqrt(sum (e_i - R y_i)^2 / (n (n-1))) / mean(y), and SE(sqrt R) = SE(R) / (2 sqrt R).
double relative_rmse_standard_error(const std::vector<double>& e, const std::vector<double>& y) {
    const double n = static_cast<double>(e.size());
    if (e.size() < 2) return NAN;
    double sum_e = 0.0, sum_y = 0.0;
    for (size_t i = 0; i < e.size(); ++i) sum_e += e[i], sum_y += y[i];
    if (sum_y <= 0.0) return NAN;
    const double r = sum_e / sum_y;
    if (r == 0.0) return 0.0;
    double sq = 0.0;
    for (size_t i = 0; i < e.size(); ++i) sq += (e[i] - r * y[i]) * (e[i] - r * y[i]);
    const double se_r = std::sqrt(sq / (n * (n - 1.0))) / (sum_y / n);
    return se_r / (2.0 * std::sqrt(r));
}

bool finite(const Color& c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

size_t count_nonfinite(const Image& image) {
    return static_cast<size_t>(std::count_if(image.pixels.begin(), image.pixels.end(), [](const Color& c) { return !finite(c); }));
}

// The pixels compare_images compares under the options, and the counts it reports of the others:
// a pixel is compared where it is selected, neither image sees an emitter and both are finite.
struct ComparedPixels {
    std::vector<uint8_t> compared;
    size_t selected = 0, excluded = 0, nonfinite = 0, count = 0;
    // Near-black reference pixels would make the relative error meaningless: those whose L1 is
    // below 1e-3 of the mean over the compared pixels have none.
    double floor_l1 = 0.0;
};

ComparedPixels compared_pixels(const Image& test, const Image& reference, const CompareOptions& options) {
    check_sizes(test, reference);
    for (const Image* layer : {options.reference_emission, options.test_emission, options.pixels})
        if (layer) check_sizes(*layer, reference);
    const size_t nonfinite_test = count_nonfinite(test), nonfinite_reference = count_nonfinite(reference);
    if (!options.allow_nonfinite)
        for (const auto& [name, count] : {std::pair{"test", nonfinite_test}, std::pair{"reference", nonfinite_reference}})
            if (count)
                throw Error(std::string("the ") + name + " image has " + std::to_string(count) + " of " +
                            std::to_string(reference.pixels.size()) +
                            " pixels NaN or infinite (--allow-nonfinite counts them and leaves them out)");
    auto sees_emitter = [](const Image* emission, size_t i) { return emission && !is_black(emission->pixels[i]); };
    ComparedPixels p;
    p.compared.resize(reference.pixels.size());
    for (size_t i = 0; i < p.compared.size(); ++i) {
        if (options.pixels && options.pixels->pixels[i] == Color(0.0f)) continue;
        ++p.selected;
        if (sees_emitter(options.reference_emission, i) || sees_emitter(options.test_emission, i)) ++p.excluded;
        else if (!finite(test.pixels[i]) || !finite(reference.pixels[i])) ++p.nonfinite;
        else p.compared[i] = 1;
    }
    if (p.excluded + p.nonfinite == p.selected)
        throw Error("no pixel to compare: of the " + std::to_string(p.selected) + " selected, " +
                    std::to_string(p.excluded) + " see an emitter and " + std::to_string(p.nonfinite) +
                    " are NaN or infinite");
    double mean_l1 = 0.0;
    for (size_t i = 0; i < reference.pixels.size(); ++i)
        if (p.compared[i]) {
            const Color& c = reference.pixels[i];
            mean_l1 += std::abs(c.r) + std::abs(c.g) + std::abs(c.b);
            ++p.count;
        }
    p.floor_l1 = 1e-3 * mean_l1 / p.count;
    return p;
}

// A compared pixel's relative error, sum_c |x-y| / sum_c |y|; NaN where its reference is near-black.
double pixel_relative_error(const dvec3& x, const dvec3& y, double floor_l1) {
    const dvec3 ae = glm::abs(x - y);
    const double ref_l1 = std::abs(y.x) + std::abs(y.y) + std::abs(y.z);
    return ref_l1 > floor_l1 && ref_l1 > 0.0 ? (ae.x + ae.y + ae.z) / ref_l1 : NAN;
}

}  // namespace

ErrorMetrics compare_images(const Image& test, const Image& reference, const CompareOptions& options) {
    const ComparedPixels p = compared_pixels(test, reference, options);
    const std::vector<uint8_t>& compared = p.compared;
    const size_t n = p.count;
    ErrorMetrics m;
    m.pixels_excluded = p.excluded;
    m.pixels_nonfinite = p.nonfinite;
    double sq = 0.0, ref_sq = 0.0, rel_sum = 0.0, relmse_sum = 0.0;
    size_t rel_count = 0;
    // Per compared pixel, for the sample's standard errors: sum_c (x-y)^2, sum_c y^2, its relMSE
    // and (above the floor) its relative error.
    const bool sample = options.pixels && options.pixels_are_a_sample;
    std::vector<double> pixel_sq, pixel_ref_sq, pixel_relmse, pixel_rel;
    for (size_t i = 0; i < test.pixels.size(); ++i) {
        if (!compared[i]) continue;
        const dvec3 x(test.pixels[i]), y(reference.pixels[i]);
        const dvec3 e = x - y;
        const double e2 = glm::dot(e, e), y2 = glm::dot(y, y), relmse = glm::dot(e * e, 1.0 / (y * y + 0.01));
        sq += e2;
        ref_sq += y2;
        relmse_sum += relmse;
        if (sample) {
            pixel_sq.push_back(e2);
            pixel_ref_sq.push_back(y2);
            pixel_relmse.push_back(relmse / 3.0);
        }
        m.mean_test += x;
        m.mean_reference += y;
        const dvec3 ae = glm::abs(e);
        m.max_abs_error = std::max({m.max_abs_error, ae.x, ae.y, ae.z});
        if (const double rel = pixel_relative_error(x, y, p.floor_l1); !std::isnan(rel)) {
            rel_sum += rel;
            ++rel_count;
            if (sample) pixel_rel.push_back(rel);
        }
    }
    m.pixels_compared = n;
    m.mean_test /= static_cast<double>(n);
    m.mean_reference /= static_cast<double>(n);
    m.relmse = relmse_sum / (3.0 * n);
    m.relative_rmse = ref_sq > 0.0 ? std::sqrt(sq / ref_sq) : (sq > 0.0 ? INFINITY : 0.0);
    m.mean_relative_error = rel_count ? rel_sum / rel_count : 0.0;
    if (sample)
        m.sample = ErrorMetrics::SampleErrors{p.selected, relative_rmse_standard_error(pixel_sq, pixel_ref_sq),
                                              standard_error(pixel_relmse), standard_error(pixel_rel)};
    return m;
}

nlohmann::json to_json(const ErrorMetrics& m) {
    nlohmann::json j = {{"relative_rmse", m.relative_rmse},
                        {"relmse", m.relmse},
                        {"mean_relative_error", m.mean_relative_error},
                        {"max_abs_error", m.max_abs_error},
                        {"pixels_compared", m.pixels_compared},
                        {"pixels_excluded", m.pixels_excluded},
                        {"pixels_nonfinite", m.pixels_nonfinite},
                        {"mean_test", {m.mean_test.x, m.mean_test.y, m.mean_test.z}},
                        {"mean_reference", {m.mean_reference.x, m.mean_reference.y, m.mean_reference.z}}};
    if (m.sample)
        j.update({{"pixels_sampled", m.sample->pixels_sampled},
                  {"relative_rmse_se", m.sample->relative_rmse_se},
                  {"relmse_se", m.sample->relmse_se},
                  {"mean_relative_error_se", m.sample->mean_relative_error_se}});
    return j;
}

ErrorMetrics Reference::measure(const Image& test, const Image* test_emission) const {
    CompareOptions o;
    if (!options.include_emitters) {
        o.reference_emission = emission ? &*emission : nullptr;
        o.test_emission = test_emission;
    }
    o.pixels = sampled ? &*sampled : nullptr;
    o.pixels_are_a_sample = true;
    o.allow_nonfinite = options.allow_nonfinite;
    return compare_images(test, image, o);
}

Reference read_reference(const std::string& path, const MeasureOptions& options) {
    Reference r{read_radiance(path), std::nullopt, read_image_layer(path, "sampled"), options};
    if (!options.include_emitters) r.emission = read_image_layer(path, "emission");
    return r;
}

Reference read_reference(const std::string& path, const MeasureOptions& options, int width, int height) {
    Reference r = read_reference(path, options);
    if (r.image.width != width || r.image.height != height)
        throw Error(path + ": the reference is " + std::to_string(r.image.width) + "x" +
                    std::to_string(r.image.height) + ", the render " + std::to_string(width) + "x" +
                    std::to_string(height));
    return r;
}

ErrorMetrics compare_files(const std::string& test, const std::string& reference, const MeasureOptions& options,
                           bool* masked) {
    const Image x = read_radiance(test);
    const Reference y = read_reference(reference, options);
    if (x.width != y.image.width || x.height != y.image.height)
        throw Error(test + " is " + std::to_string(x.width) + "x" + std::to_string(x.height) + " but " + reference +
                    " is " + std::to_string(y.image.width) + "x" + std::to_string(y.image.height));
    const std::optional<Image> x_emission =
        options.include_emitters ? std::nullopt : read_image_layer(test, "emission");
    if (masked) *masked = y.emission.has_value() || x_emission.has_value();
    return y.measure(x, x_emission ? &*x_emission : nullptr);
}

std::vector<float> relative_error_map(const Image& test, const Image& reference, const CompareOptions& options) {
    const ComparedPixels p = compared_pixels(test, reference, options);
    std::vector<float> map(reference.pixels.size(), NAN);
    for (size_t i = 0; i < map.size(); ++i)
        if (p.compared[i])
            map[i] = static_cast<float>(pixel_relative_error(dvec3(test.pixels[i]), dvec3(reference.pixels[i]), p.floor_l1));
    return map;
}

Image abs_error_image(const Image& test, const Image& reference) {
    check_sizes(test, reference);
    Image e(test.width, test.height);
    for (size_t i = 0; i < e.pixels.size(); ++i) e.pixels[i] = glm::abs(test.pixels[i] - reference.pixels[i]);
    return e;
}

}  // namespace mrcs
