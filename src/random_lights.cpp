#include "mrcs/random_lights.h"

#include "mrcs/rng.h"

#include <algorithm>
#include <map>

namespace mrcs {

std::vector<Vpl> sample_random_vpls(const std::vector<Vpl>& vpls, int count, uint64_t seed, float scene_radius) {
    if (count < 1) throw Error("--columns must be at least 1");
    std::vector<double> cdf(vpls.size());
    double total = 0.0;
    for (size_t j = 0; j < vpls.size(); ++j) cdf[j] = total += std::max(0.0, luminance(emitted_power(vpls[j], scene_radius)));
    if (!(total > 0.0)) return {};
    std::map<size_t, int> times;
    Rng rng(hash_key(seed, 0x4a4d));
    for (int k = 0; k < count; ++k) {
        const double u = rng.uniform_double() * total;
        const size_t j = std::min(vpls.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
        ++times[j];
    }
    std::vector<Vpl> out;
    for (const auto& [j, t] : times) {
        const double p = luminance(emitted_power(vpls[j], scene_radius)) / total;
        Vpl v = vpls[j];
        v.flux *= static_cast<float>(t / (count * p));
        out.push_back(v);
    }
    return out;
}

}  // namespace mrcs
