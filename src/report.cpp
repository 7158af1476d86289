#include "mrcs/report.h"

#include "mrcs/common.h"
#include "mrcs/image_io.h"
#include "mrcs/ray_tracer.h"

#include <fstream>
#include <iostream>

namespace mrcs {

Timings& Timings::operator+=(const Timings& o) {
    load += o.load, bvh += o.bvh, vpls += o.vpls, gather += o.gather, rows += o.rows, clustering += o.clustering;
    columns += o.columns, compensation += o.compensation, total += o.total;
    return *this;
}

nlohmann::json Timings::to_json() const {
    return {{"load", load}, {"bvh", bvh}, {"vpls", vpls}, {"gather", gather}, {"rows", rows},
            {"clustering", clustering}, {"columns", columns}, {"compensation", compensation}, {"total", total}};
}

nlohmann::json ShadowRayCounts::to_json() const {
    return {{"rows", rows}, {"columns", columns}, {"compensation", compensation}, {"total", total()}};
}

double mrays_per_second(const ShadowRayCounts& rays, const Timings& t) {
    const double seconds = t.rows + t.columns + t.compensation;
    return seconds > 0.0 ? static_cast<double>(rays.total()) / seconds * 1e-6 : 0.0;
}

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown";
}

nlohmann::json platform_json(const EmbreeInfo& embree) {
    return {{"cpu", cpu_model()},
            {"embree", {{"version", embree.version}, {"config", embree.config},
                        {"native_width", embree.native_width}, {"packet_width", embree.packet_width}}},
            {"build", {{"compiler", MRCS_BUILD_COMPILER}, {"flags", MRCS_BUILD_FLAGS}}}};
}

void write_json(const std::string& path, const nlohmann::json& json) {
    if (path == "-") {
        std::cout << json.dump(2) << std::endl;
        if (!std::cout) throw Error("cannot write the report to standard output");
        return;
    }
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << json.dump(2) << "\n";
        if (!out.flush()) throw Error(path + ": cannot write the report");
    });
}

}  // namespace mrcs
