// Gather points: where primary rays meet the scene, one or more per pixel, grouped into tiles
// of neighbouring pixels so that a tile against one VPL makes coherent shadow-ray packets. A pixel
// is the mean of its samples: --spp of them, or --edge-spp at edges (edge_sampling.h), each
// gather point weighted by 1 / its pixel's sample count, so every sum over a pixel's points (its
// image value, its row of A) is that mean whatever the count.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/edge_sampling.h"
#include "mrcs/environment.h"
#include "mrcs/ray_tracer.h"

#include <vector>

namespace mrcs {

struct GatherPoints {
    static constexpr int kTile = 8;  // tiles of 8 x 8 pixels, packets of 4 x 4 pixels
    int width = 0, height = 0;
    PixelSampling sampling;  // how many samples each pixel has

    // Structure of arrays, one entry per gather point that can reflect light (reflects()).
    std::vector<vec3> position, shading_normal, geometric_normal;
    // n its pixel's samples. Lambertian: albedo / (pi n), A_ij = weight . I_j . cos / d^2 . V; glossy:
    // 1 / n, A_ij = weight . f(outgoing, w_ij) . I_j . cos / d^2 . V, its BRDF evaluated per light.
    std::vector<Color> weight;
    std::vector<Brdf> brdf;
    std::vector<vec3> outgoing;     // unit, towards the camera: the BRDF's w_o
    std::vector<uint32_t> pixel;    // its pixel, y * width + x
    std::vector<uint32_t> tile_begin;  // gather points of tile t: [tile_begin[t], tile_begin[t+1])

    // Per pixel: its gather points are [pixel_first[p], pixel_first[p] + pixel_count[p]), the
    // samples that found a surface of some albedo (fewer than sampling.samples(p) where others did not).
    std::vector<uint32_t> pixel_first;
    std::vector<uint32_t> pixel_count;

    // Per pixel, averaged over its samples.
    std::vector<Color> emission;  // Le seen directly, or the sky where primary rays miss
    std::vector<Color> albedo;
    std::vector<vec3> normal;
    std::vector<float> depth;     // distance to the first hit, 0 for a miss

    size_t size() const { return pixel.size(); }
    // Gather point i's BRDF where it is evaluated per light, null where it is Lambertian (in its weight).
    const Brdf* glossy(size_t i) const { return brdf[i].is_lambertian() ? nullptr : &brdf[i]; }
    size_t tiles() const { return tile_begin.size() - 1; }
};

// Whether a surface reflects any light: a Lambertian one of some albedo, a glossy one always but
// for a black metal.
bool reflects(const SurfaceHit& hit);

// Pixel centres for spp = 1 (a uniform point of the pixel with `jitter`, so that progressive passes
// anti-alias), else spp stratified jittered samples per pixel (keyed by seed, pixel); with
// edge_spp > 0, edge_spp samples at edge pixels (make_pixel_sampling). Primary rays that miss see
// the sky, if there is one.
GatherPoints make_gather_points(const RayTracer& tracer, const ImageCamera& camera, int spp, uint64_t seed,
                                const Environment* sky = nullptr, int edge_spp = 0, bool jitter = false);

// The gather points of the listed tiles only (for timing a render on a sample of tiles).
GatherPoints select_tiles(const GatherPoints& gather, const std::vector<size_t>& tiles);

// The sub-pixel offsets in [0,1)^2 of a pixel's `count` samples: one is the centre unless `jitter`.
std::vector<vec2> pixel_samples(int count, uint64_t seed, uint32_t pixel, bool jitter = false);

}  // namespace mrcs
