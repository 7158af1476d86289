#include "mrcs/brdf.h"
#include "mrcs/rng.h"
#include "mrcs/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <vector>

using namespace mrcs;

namespace {

const vec3 kN(0.0f, 0.0f, 1.0f);

vec3 direction(float theta, float phi) {
    return vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

Brdf material(Color base, float metallic, float roughness) {
    Brdf b;
    b.base_color = base;
    b.metallic = metallic;
    b.roughness = roughness;
    return b;
}

// The integral over the hemisphere of g(wi) (a Color), a quadrature independent of Brdf::sample: stratified
// cosine directions and stratified GGX half-vectors (D cos_h, the classic Walter 2007 sampling) combined by
// the balance heuristic, so that both the diffuse term and lobes down to roughness 0.05 are resolved.
template <class F>
dvec3 integrate_hemisphere(float alpha, const vec3& wo, F g, int strata = 400) {
    const float a2 = alpha * alpha;
    auto pdf_cos = [](const vec3& wi) { return wi.z > 0.0f ? wi.z * kInvPi : 0.0f; };
    auto pdf_ggx = [&](const vec3& wi) {
        const vec3 h = glm::normalize(wo + wi);
        const float vh = glm::dot(wo, h);
        if (wi.z <= 0.0f || vh <= 0.0f || h.z <= 0.0f) return 0.0f;
        const float d = a2 * h.z * h.z + (h.x * h.x + h.y * h.y);
        return a2 / (kPi * d * d) * h.z / (4.0f * vh);
    };
    dvec3 sum(0.0);
    for (int i = 0; i < strata; ++i) {
        for (int j = 0; j < strata; ++j) {
            const float u1 = (i + 0.5f) / strata, u2 = (j + 0.5f) / strata;
            const vec3 wc = sample_cosine_hemisphere(u1, u2);
            sum += dvec3(g(wc)) / double(pdf_cos(wc) + pdf_ggx(wc));
            const float cos2 = (1.0f - u1) / (1.0f + (a2 - 1.0f) * u1), sin_h = std::sqrt(1.0f - cos2);
            const vec3 h(sin_h * std::cos(2 * kPi * u2), sin_h * std::sin(2 * kPi * u2), std::sqrt(cos2));
            if (glm::dot(wo, h) <= 0.0f) continue;  // a half-vector wo cannot see reflects nothing
            const vec3 wg = 2.0f * glm::dot(wo, h) * h - wo;
            const float p = pdf_cos(wg) + pdf_ggx(wg);
            if (p > 0.0f) sum += dvec3(g(wg)) / double(p);
        }
    }
    return sum / double(strata * strata);
}

}  // namespace

// The specification's Appendix B, term by term, at one configuration computed by hand.
TEST(Brdf, EvalIsTheSpecificationsFormula) {
    const Brdf b = material(Color(0.9f, 0.5f, 0.2f), 0.3f, 0.6f);
    const vec3 wo = glm::normalize(vec3(0.3f, 0.1f, 0.8f)), wi = glm::normalize(vec3(-0.5f, 0.2f, 0.6f));
    const double a = 0.36, a2 = a * a;
    const dvec3 h = glm::normalize(dvec3(wo) + dvec3(wi));
    const double nh = h.z, nv = wo.z, nl = wi.z, vh = glm::dot(dvec3(wo), h);
    const double D = a2 / (M_PI * std::pow(nh * nh * (a2 - 1) + 1, 2));
    const double V = 1.0 / (2.0 * (nv * std::sqrt(a2 + (1 - a2) * nl * nl) + nl * std::sqrt(a2 + (1 - a2) * nv * nv)));
    const double w = std::pow(1 - vh, 5);
    const dvec3 base(b.base_color);
    const dvec3 metal = D * V * (base + (1.0 - base) * w);
    const double fd = 0.04 + 0.96 * w;
    const dvec3 dielectric = (1 - fd) * base / M_PI + fd * D * V;
    const dvec3 expected = 0.7 * dielectric + 0.3 * metal;
    const Color f = b.eval(kN, wo, wi);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[c], expected[c], 1e-5 * expected[c]) << c;
}

TEST(Brdf, LambertIsBaseColourOverPiAboveTheHorizonOnly) {
    const Brdf b = lambertian_brdf(Color(0.5f, 0.25f, 1.0f));
    EXPECT_EQ(b.eval(kN, direction(0.3f, 0), direction(1.2f, 2)), Color(0.5f, 0.25f, 1.0f) * kInvPi);
    EXPECT_EQ(b.eval(kN, direction(0.3f, 0), -direction(1.2f, 2)), Color(0.0f));
    EXPECT_EQ(b.albedo(kN, direction(1.4f, 1)), Color(0.5f, 0.25f, 1.0f));
}

TEST(Brdf, IsZeroBelowEitherHorizon) {
    const Brdf b = material(Color(1.0f), 0.5f, 0.5f);
    EXPECT_EQ(b.eval(kN, direction(0.3f, 0), vec3(0.6f, 0, -0.8f)), Color(0.0f));
    EXPECT_EQ(b.eval(kN, vec3(0.6f, 0, -0.8f), direction(0.3f, 0)), Color(0.0f));
    EXPECT_EQ(b.pdf(kN, direction(0.3f, 0), vec3(0.6f, 0, -0.8f)), 0.0f);
}

TEST(Brdf, IsReciprocal) {
    Rng rng(7);
    for (int k = 0; k < 2000; ++k) {
        const Brdf b = material(Color(rng.uniform(), rng.uniform(), rng.uniform()), rng.uniform(), 0.05f + 0.95f * rng.uniform());
        const vec3 wo = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
        const vec3 wi = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
        const Color a = b.eval(kN, wo, wi), c = b.eval(kN, wi, wo);
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(a[ch], c[ch], 1e-5f * glm::max(1.0f, a[ch])) << k;
    }
}

// A white surface: int f cos dwi for every view, roughness and metallic. The metal is a GGX lobe alone:
// at most 1, near 1 when smooth, and at roughness 1 seen head-on the closed form 1 - ln 2 (D = 1/pi,
// V = 1 / (2 (1 + cos_i))): single scattering loses the rest. The dielectric's fresnel_mix (Appendix B)
// gives the diffuse term 1 - F(|v.h|) at every wi, which is not what the specular layer took: at most
// 1 up to 30 degrees from the normal, 1.017 at 57 and 1.19 at 74 degrees (smooth, metallic 0): the
// specification says that coupling is not energy conserving. The bounds below are what it reaches.
TEST(Brdf, WhiteFurnace) {
    for (float roughness : {0.05f, 0.1f, 0.25f, 0.5f, 0.75f, 1.0f}) {
        for (float theta : {0.0f, 0.5f, 1.0f, 1.3f}) {
            const vec3 wo = direction(theta, 0.4f);
            for (float metallic : {0.0f, 0.5f, 1.0f}) {
                const Brdf b = material(Color(1.0f), metallic, roughness);
                const double e = integrate_hemisphere(b.alpha(), wo, [&](const vec3& wi) { return b.eval(kN, wo, wi) * wi.z; }).x;
                const double bound = theta <= 0.5f ? 1.0 : 1.0 + (theta <= 1.0f ? 0.02 : 0.2) * (1.0 - metallic);
                EXPECT_LE(e, bound + 1e-3) << roughness << " " << theta << " " << metallic;
                if (metallic == 1.0f && roughness <= 0.1f && theta <= 1.0f) EXPECT_NEAR(e, 1.0, 2e-3) << roughness << " " << theta;
                if (metallic == 1.0f && roughness == 1.0f && theta == 0.0f) EXPECT_NEAR(e, 1.0 - std::log(2.0), 1e-3);
                EXPECT_NEAR(e, b.albedo(kN, wo).x, 1e-3) << roughness << " " << theta << " " << metallic;
            }
        }
    }
}

namespace {

// The regularised upper incomplete gamma function Q(a, x) (Numerical Recipes' gammq): the p-value of
// a chi-squared statistic x with 2a degrees of freedom.
double gamma_q(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
    if (x < a + 1.0) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 10000 && std::abs(term) > 1e-15 * std::abs(sum); ++n) sum += term *= x / (a + n);
        return 1.0 - sum * std::exp(log_prefix);
    }
    double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        d = std::abs(d) < 1e-300 ? 1e-300 : 1.0 / d;
        c = b + an / c;
        if (std::abs(c) < 1e-300) c = 1e-300;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-15) break;
    }
    return std::exp(log_prefix) * h;
}

struct Case {
    Color base;
    float metallic, roughness, theta_o;
};

const Case kCases[] = {
    {Color(0.8f, 0.5f, 0.2f), 0.0f, 1.0f, 0.3f},  {Color(0.8f, 0.5f, 0.2f), 0.0f, 0.25f, 1.2f},
    {Color(0.9f), 1.0f, 0.25f, 0.3f},              {Color(0.9f), 1.0f, 0.6f, 1.2f},
    {Color(0.3f, 0.6f, 0.9f), 0.5f, 0.4f, 0.8f},   {Color(0.05f), 0.0f, 0.3f, 0.0f},
    {Color(1.0f), 0.2f, 0.8f, 1.45f},
};

}  // namespace

TEST(Brdf, SampleWeightIsFCosOverPdf) {
    Rng rng(3);
    for (const Case& c : kCases) {
        const Brdf b = material(c.base, c.metallic, c.roughness);
        const vec3 wo = direction(c.theta_o, 0.7f);
        for (int k = 0; k < 1000; ++k) {
            const auto s = b.sample(kN, wo, vec2(rng.uniform(), rng.uniform()), rng.uniform());
            if (!s) continue;
            ASSERT_GT(s->wi.z, 0.0f);
            ASSERT_NEAR(s->pdf, b.pdf(kN, wo, s->wi), 1e-4f * s->pdf);
            const Color expected = b.eval(kN, wo, s->wi) * s->wi.z / s->pdf;
            for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(s->weight[ch], expected[ch], 1e-4f * expected[ch] + 1e-7f);
        }
    }
}

// The lambert model samples exactly as mrcs's diffuse bounces did: the same direction from the same numbers.
TEST(Brdf, LambertSamplesTheCosineAsBefore) {
    const Brdf b = lambertian_brdf(Color(0.7f, 0.2f, 0.4f));
    const vec3 n = glm::normalize(vec3(0.2f, -0.5f, 0.7f)), wo = glm::normalize(vec3(0.0f, 0.0f, 1.0f));
    Rng rng(5);
    for (int k = 0; k < 100; ++k) {
        const float u1 = rng.uniform(), u2 = rng.uniform();
        const auto s = b.sample(n, wo, vec2(u1, u2), 0.5f);
        const vec3 before = glm::normalize(Frame(n).to_world(sample_cosine_hemisphere(u1, u2)));
        if (glm::dot(before, n) <= 0.0f) continue;
        ASSERT_TRUE(s);
        EXPECT_EQ(s->wi, before);
        EXPECT_EQ(s->weight, b.base_color);
    }
}

// The density integrates to the probability that sample() returns a direction (a visible normal can
// reflect wo below the horizon), and never past 1.
TEST(Brdf, PdfIntegratesToTheSampledShare) {
    Rng rng(11);
    for (const Case& c : kCases) {
        const Brdf b = material(c.base, c.metallic, c.roughness);
        const vec3 wo = direction(c.theta_o, 0.0f);
        // A midpoint rule in (theta, phi): every case's lobe is wide enough for it.
        double integral = 0.0;
        constexpr int kTheta = 1000, kPhi = 2000;
        for (int i = 0; i < kTheta; ++i)
            for (int j = 0; j < kPhi; ++j) {
                const double theta = 0.5 * M_PI * (i + 0.5) / kTheta, phi = 2 * M_PI * (j + 0.5) / kPhi;
                const vec3 wi(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
                integral += b.pdf(kN, wo, wi) * std::sin(theta);
            }
        integral *= (0.5 * M_PI / kTheta) * (2 * M_PI / kPhi);
        const int n = 200000;
        int returned = 0;
        for (int k = 0; k < n; ++k) returned += b.sample(kN, wo, vec2(rng.uniform(), rng.uniform()), rng.uniform()).has_value();
        const double share = double(returned) / n, sigma = std::sqrt(share * (1 - share) / n);
        EXPECT_LE(integral, 1.0 + 1e-3) << c.roughness << " " << c.theta_o;
        EXPECT_NEAR(integral, share, 1e-3 + 4 * sigma) << c.roughness << " " << c.theta_o;
    }
}

// Pearson's chi-squared test of sample()'s histogram over (theta, phi) cells against the pdf
// integrated over each cell, as Mitsuba tests its BSDFs: cells expecting under 5 samples are pooled,
// the directions sample() does not return are one more cell.
TEST(Brdf, SamplesFollowThePdfChiSquared) {
    constexpr int kTheta = 16, kPhi = 32, kSub = 12, kSamples = 200000;
    const double significance = 0.01 / std::size(kCases);
    Rng rng(13);
    for (const Case& c : kCases) {
        const Brdf b = material(c.base, c.metallic, c.roughness);
        const vec3 wo = direction(c.theta_o, 0.3f);
        std::vector<double> observed(kTheta * kPhi + 1, 0.0), expected(kTheta * kPhi + 1, 0.0);
        for (int k = 0; k < kSamples; ++k) {
            const auto s = b.sample(kN, wo, vec2(rng.uniform(), rng.uniform()), rng.uniform());
            if (!s) {
                observed.back() += 1;
                continue;
            }
            const int i = glm::min(int(std::acos(glm::min(s->wi.z, 1.0f)) / (0.5f * kPi) * kTheta), kTheta - 1);
            const float phi = std::atan2(s->wi.y, s->wi.x);
            const int j = glm::min(int((phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi) * kPhi), kPhi - 1);
            observed[i * kPhi + j] += 1;
        }
        double total = 0.0;
        for (int i = 0; i < kTheta; ++i)
            for (int j = 0; j < kPhi; ++j) {
                double p = 0.0;
                for (int a = 0; a < kSub; ++a)
                    for (int q = 0; q < kSub; ++q) {
                        const double theta = 0.5 * M_PI * (i + (a + 0.5) / kSub) / kTheta, phi = 2 * M_PI * (j + (q + 0.5) / kSub) / kPhi;
                        const double r = std::sin(theta);
                        p += r * b.pdf(kN, wo, vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(std::cos(theta))));
                    }
                expected[i * kPhi + j] = p * (0.5 * M_PI / kTheta) * (2 * M_PI / kPhi) / (kSub * kSub) * kSamples;
                total += expected[i * kPhi + j];
            }
        expected.back() = glm::max(0.0, kSamples - total);
        // Pool the cells expecting few samples, in increasing order, as Mitsuba does.
        std::vector<int> order(expected.size());
        for (size_t k = 0; k < order.size(); ++k) order[k] = int(k);
        std::sort(order.begin(), order.end(), [&](int x, int y) { return expected[x] < expected[y]; });
        double chi2 = 0.0, pooled_e = 0.0, pooled_o = 0.0;
        int dof = -1;
        for (int k : order) {
            if (expected[k] == 0.0) {
                ASSERT_EQ(observed[k], 0.0) << "samples where the pdf is 0, cell " << k;
                continue;
            }
            if (expected[k] < 5.0) {
                pooled_e += expected[k];
                pooled_o += observed[k];
            } else {
                chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
                ++dof;
            }
        }
        if (pooled_e > 0.0) {
            chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
            ++dof;
        }
        const double p_value = gamma_q(0.5 * dof, 0.5 * chi2);
        EXPECT_GT(p_value, significance) << "chi2 " << chi2 << " dof " << dof << " roughness " << c.roughness
                                         << " metallic " << c.metallic << " theta_o " << c.theta_o;
    }
}

// The tabulated albedo against the mean of sample() weights (an unbiased estimate of int f cos).
TEST(Brdf, AlbedoMatchesMonteCarlo) {
    Rng rng(17);
    for (int k = 0; k < 40; ++k) {
        const Brdf b = material(Color(rng.uniform(), rng.uniform(), rng.uniform()), rng.uniform(), rng.uniform());
        const vec3 wo = direction(1.55f * rng.uniform(), 0.0f);
        const int n = 100000;
        dvec3 sum(0.0), sum2(0.0);
        for (int s = 0; s < n; ++s) {
            const auto x = b.sample(kN, wo, vec2(rng.uniform(), rng.uniform()), rng.uniform());
            if (!x) continue;
            sum += dvec3(x->weight);
            sum2 += dvec3(x->weight) * dvec3(x->weight);
        }
        const dvec3 mean = sum / double(n), sigma = glm::sqrt(glm::max(dvec3(0.0), sum2 / double(n) - mean * mean) / double(n));
        const Color a = b.albedo(kN, wo);
        for (int ch = 0; ch < 3; ++ch)
            EXPECT_NEAR(a[ch], mean[ch], 1e-3 + 4 * sigma[ch]) << "roughness " << b.roughness << " metallic " << b.metallic
                                                                << " cos_o " << wo.z << " channel " << ch;
    }
}
