// Edge-adaptive pixel sampling (docs/DESIGN.md section 15): the pixels that straddle an edge get
// --edge-spp samples, every other pixel keeps --spp. Edges are found from one centre hit per pixel,
// before any sample is placed, so the choice does not depend on the samples' own randomness.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/ray_tracer.h"

#include <nlohmann/json.hpp>

#include <vector>

namespace mrcs {

// A neighbour's centre hit is across an edge when the two differ by more than these.
constexpr float kEdgeNormalDegrees = 25.0f;  // angle between the shading normals
// |the neighbour's depth - the depth the pixel's own surface plane predicts along the neighbour's
// ray| over the neighbour's depth. Against the plane, not the pixel's own depth: a wall seen at a
// grazing angle changes depth by more than 2% a pixel, yet is flat.
constexpr float kEdgeDepthRatio = 0.02f;

// Per pixel (y * width + x), 1 where one of its 8 neighbours' centre hits is across an edge from its
// own: another mesh or material (a miss against a hit included), another emission, a normal or a
// depth past the thresholds above. Two misses are never an edge (the sky is emission, not an edge).
// The pixels of the image's border have neighbours too: the centres one pixel outside the image.
std::vector<uint8_t> find_edge_pixels(const RayTracer& tracer, const ImageCamera& camera);

// How many samples each pixel gets.
struct PixelSampling {
    int spp = 1;
    int edge_spp = 0;           // 0: off, every pixel gets spp
    std::vector<uint8_t> edge;  // find_edge_pixels's mask; empty when off

    int samples(uint32_t pixel) const { return !edge.empty() && edge[pixel] ? edge_spp : spp; }
    size_t edge_pixels() const;                  // 0 when off
    uint64_t total_samples(size_t pixels) const;  // over the image's pixels
};

// Refuses, naming the flag, an --spp below 1 and an --edge-spp (other than 0, off) below --spp:
// edge pixels never get fewer samples than the others.
void check_pixel_sampling(int spp, int edge_spp);

// spp at every pixel, or with edge_spp > 0, edge_spp at the pixels find_edge_pixels marks.
PixelSampling make_pixel_sampling(const RayTracer& tracer, const ImageCamera& camera, int spp, int edge_spp);

// The report's `gather_points` (samples over the image's pixels: primary rays) and `edge_pixels`.
nlohmann::json to_json(const PixelSampling& sampling, size_t pixels);

}  // namespace mrcs
