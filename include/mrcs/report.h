// The JSON report of a run (docs/DESIGN.md section 7): its key names are a contract.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>

namespace mrcs {

struct EmbreeInfo;

// Seconds of each phase of a run; absent phases stay 0.
struct Timings {
    // gather: the camera rays of the VPL methods' gather points (the path tracer's are in columns).
    double load = 0, bvh = 0, vpls = 0, gather = 0, rows = 0, clustering = 0, columns = 0, compensation = 0, total = 0;
    // Adds each phase's seconds: a run's preparation and its method's phases make its timings.
    Timings& operator+=(const Timings& other);
    nlohmann::json to_json() const;
};

struct ShadowRayCounts {
    uint64_t rows = 0, columns = 0, compensation = 0;  // compensation: --bias-compensation's gather and shadow rays
    uint64_t total() const { return rows + columns + compensation; }
    nlohmann::json to_json() const;
};

// Shadow rays of the render phases over their seconds, in millions per second.
double mrays_per_second(const ShadowRayCounts& rays, const Timings& t);

// Where a run's numbers come from: `cpu` (the model name), `embree` {version, config,
// native_width, packet_width} and `build` {compiler, flags}. Every report carries them, since
// timings and the last bits of an image depend on the kernels that ran.
nlohmann::json platform_json(const EmbreeInfo& embree);
std::string cpu_model();

// Writes indented JSON atomically; "-" writes it to standard output.
void write_json(const std::string& path, const nlohmann::json& json);

// Seconds since construction.
class Stopwatch {
public:
    Stopwatch() : start_(std::chrono::steady_clock::now()) {}
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

private:
    std::chrono::steady_clock::time_point start_;
};

}  // namespace mrcs
