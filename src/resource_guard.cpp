#include "mrcs/resource_guard.h"

#include "mrcs/gather.h"
#include "mrcs/hemicube.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace mrcs {

const char* const kVplFlags = "--area-samples, --hemicube, --levels";
const char* const kGatherFlags = "--width, --height, --spp, --edge-spp";
const char* const kImageFlags = "--width, --height";

double vpl_count_bound(const Scene& scene, const VplOptions& options, bool sky) {
    // Doubles: the bound of a typo (--levels 16 --hemicube 4096) overflows any integer.
    const double punctual = static_cast<double>(scene.punctual_lights.size());
    const double cosine0 = static_cast<double>(scene.area_lights.size()) * options.area_samples;
    // Suns (glTF's and the sky's) shoot their level 1 through G x G orthographic grids.
    const double suns = static_cast<double>(scene.directional_lights.size()), sky_suns = sky ? options.env_lights : 0.0;
    const double sun_rays = suns * options.sun_grid * options.sun_grid +
                            sky_suns * options.env_grid * options.env_grid;
    double total = cosine0 + punctual + suns + sky_suns, level = total;
    for (int k = 0; k < options.levels; ++k) {
        const double n = options.resolution_for_source_level(k), rays = 3.0 * n * n;
        // Only level 0 holds punctual (isotropic) sources and suns; every deposited VPL is a cosine one.
        level = k == 0 ? cosine0 * rays + punctual * 2.0 * rays + sun_rays : level * rays;
        total += level;
    }
    return total;
}

double MemoryEstimate::total() const {
    double sum = 0.0;
    for (const Part& part : parts_) sum += part.bytes;
    return sum;
}

const MemoryEstimate::Part& MemoryEstimate::largest() const {
    return *std::max_element(parts_.begin(), parts_.end(), [](const Part& a, const Part& b) { return a.bytes < b.bytes; });
}

std::string MemoryEstimate::describe() const {
    std::vector<Part> parts = parts_;
    std::stable_sort(parts.begin(), parts.end(), [](const Part& a, const Part& b) { return a.bytes > b.bytes; });
    std::string text = format_bytes(total());
    for (size_t i = 0; i < parts.size(); ++i) text += (i == 0 ? ": " : ", ") + parts[i].name + " " + format_bytes(parts[i].bytes);
    return text;
}

std::string format_bytes(double bytes) {
    static const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
    int u = 0;
    while (bytes >= 1000.0 && u < 6) bytes /= 1000.0, ++u;
    char text[48];
    if (bytes >= 1000.0) std::snprintf(text, sizeof text, "%.3g %s", bytes, units[u]);  // past exabytes
    else std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.3g %s", bytes, units[u]);
    return text;
}

double vpl_memory(double vpls, const VplOptions& options, int threads) {
    // The set, its vector's growth (old and new buffer during a reallocation) and the per-source
    // lists a level is gathered from before it is appended.
    double bytes = 3.0 * vpls * sizeof(Vpl);
    // generate_vpls builds a hemicube (3N^2 texels) and a cube (6N^2) for every listed resolution,
    // and each thread holds the rays of the source it shoots (direction and weight).
    const std::set<int> resolutions(options.hemicube.begin(), options.hemicube.end());
    double largest = 0.0;
    for (int n : resolutions) {
        const double texels = 9.0 * n * n;
        bytes += texels * sizeof(CubeTexel);
        largest = std::max(largest, 6.0 * n * n);
    }
    return bytes + threads * largest * (sizeof(vec3) + sizeof(float));
}

double gather_memory(int width, int height, int spp, int edge_spp) {
    // Before the edges are found: as if every pixel were one.
    const double pixels = static_cast<double>(width) * height, points = pixels * std::max(spp, edge_spp);
    const GatherPoints g;
    // Per point: position, two normals, weight, BRDF, outgoing direction, pixel; while made, also its
    // SurfaceHit, pixel, sample count and outgoing direction.
    const double per_point = 3 * sizeof(g.position[0]) + sizeof(g.weight[0]) + sizeof(g.brdf[0]) +
                             sizeof(g.outgoing[0]) + sizeof(g.pixel[0]) + sizeof(SurfaceHit) + sizeof(uint32_t) +
                             sizeof(int) + sizeof(vec3);
    // Per pixel: first and count, emission, albedo, normal, depth.
    // With edges, also the edge mask, and the centre hits while they are found (under two SurfaceHits each).
    const double per_pixel = sizeof(g.pixel_first[0]) + sizeof(g.pixel_count[0]) + sizeof(g.emission[0]) +
                             sizeof(g.albedo[0]) + sizeof(g.normal[0]) + sizeof(g.depth[0]) +
                             (edge_spp > 0 ? sizeof(g.sampling.edge[0]) + 2 * sizeof(SurfaceHit) : 0);
    return points * per_point + pixels * per_pixel;
}

namespace {

// A number of bytes from the first line of a file ("max" or unreadable: none).
double read_bytes_file(const std::string& path) {
    std::ifstream in(path);
    double value = 0.0;
    return in >> value ? value : -1.0;
}

// A "Key:   123 kB" line of a /proc file, in bytes; -1 if absent.
double read_proc_kb(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(key + ":", 0) == 0) {
            std::istringstream fields(line.substr(key.size() + 1));
            double kb = 0.0;
            if (fields >> kb) return kb * 1024.0;
        }
    return -1.0;
}

}  // namespace

double available_memory() {
    double available = read_proc_kb("/proc/meminfo", "MemAvailable");
    auto lower_to = [&](double other) {
        if (other >= 0.0 && (available < 0.0 || other < available)) available = other;
    };
    // cgroup v2 (containers, systemd slices): what is left under memory.max.
    const double cgroup_max = read_bytes_file("/sys/fs/cgroup/memory.max");
    const double cgroup_used = read_bytes_file("/sys/fs/cgroup/memory.current");
    if (cgroup_max > 0.0 && cgroup_used >= 0.0) lower_to(std::max(0.0, cgroup_max - cgroup_used));
    // MRCS_MAX_MEMORY (bytes) caps it: a share of a machine others use too, or a fuzzer's budget.
    if (const char* cap = std::getenv("MRCS_MAX_MEMORY")) lower_to(std::strtod(cap, nullptr));
    // ulimit -v counts address space, which this process already uses some of.
    rlimit limit{};
    if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
        const double used = read_proc_kb("/proc/self/status", "VmSize");
        lower_to(std::max(0.0, static_cast<double>(limit.rlim_cur) - std::max(0.0, used)));
    }
    return std::max(0.0, available);
}

void check_resources(double vpl_bound, const MemoryEstimate& memory, const ResourceLimits& limits) {
    if (vpl_bound > static_cast<double>(limits.max_vpls)) {
        char count[32];
        std::snprintf(count, sizeof count, "%.4g", vpl_bound);
        throw Error(std::string("the VPL set could grow to ") + count + " VPLs, over --max-vpls " +
                    std::to_string(limits.max_vpls) + "; lower --levels, --hemicube or --area-samples, or raise --max-vpls");
    }
    const bool given = limits.max_memory > 0.0;
    const double limit = given ? limits.max_memory : available_memory();
    if (!given && limit <= 0.0) return;  // no /proc (not Linux): nothing to measure against
    if (memory.total() > limit) {
        char total[32];
        std::snprintf(total, sizeof total, "%.4g", memory.total());
        throw Error(std::string("the run needs about ") + total + " bytes (" + memory.describe() + "), more than " +
                    (given ? "--max-memory " + format_bytes(limit) : "the " + format_bytes(limit) + " of memory available") +
                    "; lower " + memory.largest().flags + (given ? ", or raise --max-memory" : ", or set --max-memory"));
    }
}

}  // namespace mrcs
