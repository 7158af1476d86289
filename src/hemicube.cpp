#include "mrcs/hemicube.h"

namespace mrcs {

namespace {

void check_resolution(int n) {
    if (n < 2 || n % 2 != 0) throw Error("hemicube resolution must be even and at least 2, got " + std::to_string(n));
}

void renormalise(std::vector<CubeTexel>& texels) {
    const double sum = raw_form_factor_sum(texels);
    for (CubeTexel& t : texels) t.form_factor = static_cast<float>(t.raw_form_factor / sum);
}

// Adds the texels of one face: origin + a*axis_a + b*axis_b with a in [a0,a1], b in [b0,b1].
template <class FormFactor>
void add_face(std::vector<CubeTexel>& out, vec3 origin, vec3 axis_a, vec3 axis_b, float a0, float a1, int na,
              float b0, float b1, int nb, FormFactor ff) {
    const float da = (a1 - a0) / na, db = (b1 - b0) / nb;
    for (int j = 0; j < nb; ++j)
        for (int i = 0; i < na; ++i) {
            const float a = a0 + (i + 0.5f) * da, b = b0 + (j + 0.5f) * db;
            CubeTexel t;
            t.centre = origin + a * axis_a + b * axis_b;
            t.half_u = 0.5f * da * axis_a;
            t.half_v = 0.5f * db * axis_b;
            const double d2 = static_cast<double>(a) * a + static_cast<double>(b) * b;
            t.raw_form_factor = ff(a, b, static_cast<double>(da) * db);
            t.distance_weight = static_cast<float>(1.0 / std::sqrt(1.0 + d2));
            out.push_back(t);
        }
}

}  // namespace

std::vector<CubeTexel> make_hemicube(int n) {
    check_resolution(n);
    std::vector<CubeTexel> texels;
    texels.reserve(3 * n * n);
    const double pi = 3.14159265358979323846;
    auto front = [&](double x, double y, double dA) { double s = x * x + y * y + 1.0; return dA / (pi * s * s); };
    auto side = [&](double u, double z, double dA) { double s = u * u + z * z + 1.0; return z * dA / (pi * s * s); };
    add_face(texels, vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0), -1, 1, n, -1, 1, n, front);
    add_face(texels, vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1), -1, 1, n, 0, 1, n / 2, side);
    add_face(texels, vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1), -1, 1, n, 0, 1, n / 2, side);
    add_face(texels, vec3(0, 1, 0), vec3(1, 0, 0), vec3(0, 0, 1), -1, 1, n, 0, 1, n / 2, side);
    add_face(texels, vec3(0, -1, 0), vec3(1, 0, 0), vec3(0, 0, 1), -1, 1, n, 0, 1, n / 2, side);
    renormalise(texels);
    return texels;
}

std::vector<CubeTexel> make_cube(int n) {
    check_resolution(n);
    std::vector<CubeTexel> texels;
    texels.reserve(6 * n * n);
    const double pi = 3.14159265358979323846;
    auto ff = [&](double u, double v, double dA) { return dA / (4.0 * pi * std::pow(u * u + v * v + 1.0, 1.5)); };
    const vec3 axes[3] = {vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1)};
    for (int k = 0; k < 3; ++k)
        for (float s : {1.0f, -1.0f})
            add_face(texels, s * axes[k], axes[(k + 1) % 3], axes[(k + 2) % 3], -1, 1, n, -1, 1, n, ff);
    renormalise(texels);
    return texels;
}

double raw_form_factor_sum(const std::vector<CubeTexel>& texels) {
    double sum = 0.0;
    for (const CubeTexel& t : texels) sum += t.raw_form_factor;
    return sum;
}

}  // namespace mrcs
