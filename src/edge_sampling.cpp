#include "mrcs/edge_sampling.h"

#include <tbb/parallel_for.h>

#include <numeric>

namespace mrcs {

namespace {

// A pixel's centre ray and what it sees, as far as edges go.
struct CentreHit {
    vec3 origin{0.0f}, direction{0.0f};
    bool valid = false;
    uint32_t mesh = 0, material = 0;
    vec3 position{0.0f}, geometric_normal{0.0f}, shading_normal{0.0f};
    float depth = 0.0f;
    Color emission{0.0f};
};

// Whether b's depth is more than kEdgeDepthRatio away from the depth a's plane predicts along b's ray.
bool off_plane(const CentreHit& a, const CentreHit& b) {
    const float facing = glm::dot(a.geometric_normal, b.direction);
    const float predicted = glm::dot(a.geometric_normal, a.position - b.origin) / facing;
    return !(std::abs(b.depth - predicted) <= kEdgeDepthRatio * b.depth);  // a plane seen edge-on: NaN or infinite
}

bool across_edge(const CentreHit& a, const CentreHit& b) {
    static const float cos_limit = std::cos(kEdgeNormalDegrees * kPi / 180.0f);
    if (a.valid != b.valid) return true;
    if (!a.valid) return false;
    return a.mesh != b.mesh || a.material != b.material || a.emission != b.emission ||
           glm::dot(a.shading_normal, b.shading_normal) < cos_limit || off_plane(a, b);
}

}  // namespace

std::vector<uint8_t> find_edge_pixels(const RayTracer& tracer, const ImageCamera& camera) {
    const Scene& scene = tracer.scene();
    const int w = camera.width(), h = camera.height();
    // With a ring of pixels just outside the image, so that every pixel has 8 neighbours: an edge
    // inside a border pixel (a wall's end framed at the image's edge) shows against the ring.
    const int ring_w = w + 2;
    auto at = [&](int x, int y) { return static_cast<size_t>(y + 1) * ring_w + (x + 1); };
    std::vector<CentreHit> hits(static_cast<size_t>(ring_w) * (h + 2));
    tbb::parallel_for(-1, h + 1, [&](int y) {
        for (int x = -1; x <= w; ++x) {
            CentreHit& c = hits[at(x, y)];
            c.origin = camera.origin(x + 0.5f, y + 0.5f);
            c.direction = camera.direction(x + 0.5f, y + 0.5f);
            const Hit hit = tracer.intersect(c.origin, c.direction);
            if (!hit.valid) continue;
            const SurfaceHit s = scene.surface_at(hit.triangle, hit.u, hit.v, c.direction);
            c.valid = true;
            c.mesh = scene.mesh_of(hit.triangle);
            c.material = scene.triangle_material[hit.triangle];
            c.position = s.position;
            c.geometric_normal = s.geometric_normal;
            c.shading_normal = s.shading_normal;
            c.depth = hit.t;
            c.emission = s.emission;
        }
    });
    std::vector<uint8_t> edge(static_cast<size_t>(w) * h, 0);
    tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
            uint8_t& mark = edge[static_cast<size_t>(y) * w + x];
            for (int dy = -1; dy <= 1 && !mark; ++dy)
                for (int dx = -1; dx <= 1 && !mark; ++dx)
                    mark = (dx != 0 || dy != 0) && across_edge(hits[at(x, y)], hits[at(x + dx, y + dy)]);
        }
    });
    return edge;
}

size_t PixelSampling::edge_pixels() const { return std::accumulate(edge.begin(), edge.end(), size_t(0)); }

uint64_t PixelSampling::total_samples(size_t pixels) const {
    const uint64_t edges = edge_pixels();
    return (pixels - edges) * static_cast<uint64_t>(spp) + edges * static_cast<uint64_t>(edge_spp);
}

void check_pixel_sampling(int spp, int edge_spp) {
    if (spp < 1) throw Error("--spp must be at least 1");
    if (edge_spp < 0) throw Error("--edge-spp must be at least 1 (0: off)");
    if (edge_spp > 0 && edge_spp < spp)
        throw Error("--edge-spp " + std::to_string(edge_spp) + " is below --spp " + std::to_string(spp) +
                    ": edge pixels would get fewer samples than the others; give at least --spp, or 0 for off");
}

PixelSampling make_pixel_sampling(const RayTracer& tracer, const ImageCamera& camera, int spp, int edge_spp) {
    check_pixel_sampling(spp, edge_spp);
    PixelSampling s{spp, edge_spp, {}};
    if (edge_spp > 0) s.edge = find_edge_pixels(tracer, camera);
    return s;
}

nlohmann::json to_json(const PixelSampling& s, size_t pixels) {
    return {{"gather_points", s.total_samples(pixels)}, {"edge_pixels", s.edge_pixels()}};
}

}  // namespace mrcs
