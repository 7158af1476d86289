// The resource guard: what a run will need, bounded from above from its settings alone, before
// anything big is allocated or any VPL is shot, so that a typo in a flag is refused at once
// instead of ending in std::bad_alloc, the kernel's out-of-memory killer or a week of shooting.
#pragma once

#include "mrcs/scene.h"
#include "mrcs/vpl.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mrcs {

// The flags --max-memory, --max-vpls and (mrcs matrix) --max-matrix-bytes. They never change an image.
struct ResourceLimits {
    double max_memory = 0.0;        // bytes; 0: the memory available when the run starts
    int64_t max_vpls = 10'000'000;  // refuse a run whose VPL set could grow past this
    double max_matrix_bytes = 2.0 * (1ull << 30);  // refuse to write a larger A
};

// An upper bound of the size of the VPL set generate_vpls makes: level 0 exactly (area lights x
// area samples + punctual lights + suns, and with a sky its --env-lights sky suns), then at most one
// VPL per ray shot, 3N^2 rays per cosine VPL, 6N^2 per punctual one and G^2 per sun (--sun-grid,
// --env-grid). Exact when every ray hits a surface of non-zero albedo (a closed room).
double vpl_count_bound(const Scene& scene, const VplOptions& options, bool sky = false);

// Peak memory of a run, as named parts in bytes (upper bounds, not counting the loaded scene),
// each with the flags that shrink it.
class MemoryEstimate {
public:
    struct Part {
        std::string name;
        double bytes;
        std::string flags;  // "--width, --height, --spp, --edge-spp"
    };
    void add(const std::string& name, double bytes, const std::string& flags) { parts_.push_back({name, bytes, flags}); }
    double total() const;
    const Part& largest() const;
    std::string describe() const;  // "1.2 GB: gather points 1 GB, VPLs 200 MB"

private:
    std::vector<Part> parts_;
};

// The flags that shrink each part, for the estimates' messages.
extern const char* const kVplFlags;     // "--area-samples, --hemicube, --levels"
extern const char* const kGatherFlags;  // "--width, --height, --spp, --edge-spp"
extern const char* const kImageFlags;   // "--width, --height"

// Memory of the VPL set with its shooting (hemicube tables, per-thread ray lists) for `vpls` VPLs.
double vpl_memory(double vpls, const VplOptions& options, int threads);
// Memory of the gather points of a width x height image at spp samples per pixel, edge_spp at
// edges (0: off).
double gather_memory(int width, int height, int spp, int edge_spp);

// The memory this process can still take: MemAvailable from /proc/meminfo, or less where a
// cgroup memory limit, an address-space limit (ulimit -v) or the environment variable
// MRCS_MAX_MEMORY (bytes) leaves less. 0 if unknown.
double available_memory();

// Refuses (Error naming the estimate, the limit and the flags to change) a run whose VPL bound
// is over limits.max_vpls or whose memory is over limits.max_memory (default: available_memory()).
void check_resources(double vpl_bound, const MemoryEstimate& memory, const ResourceLimits& limits);

// "12.3 GB": bytes in decimal units, for messages.
std::string format_bytes(double bytes);

}  // namespace mrcs
