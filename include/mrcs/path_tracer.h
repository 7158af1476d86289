// An independent, unbiased estimate of the same light transport: a path tracer with next-event
// estimation to the area, punctual and directional lights and the sky, and no clamping.
// --materials gltf: every vertex samples its BRDF (brdf.h), and the area lights and the sky are
// reached both ways, weighed by the power heuristic; punctual lights and suns by light sampling.
// --materials lambert: the diffuse path tracer mrcs had before, byte for byte: cosine bounces, and
// light reached by next-event estimation only (one sky direction per vertex, drawn by the sky's own
// importance distribution): bounce rays that miss or hit an emitter add nothing.
#pragma once

#include "mrcs/camera.h"
#include "mrcs/edge_sampling.h"
#include "mrcs/environment.h"
#include "mrcs/ranks.h"
#include "mrcs/ray_tracer.h"

#include <vector>

namespace mrcs {

struct PathTracerOptions {
    int spp = 64;
    int max_bounces = 1;  // bounces after the first hit: 0 = direct light only
    uint64_t seed = 1;
    const Environment* sky = nullptr;  // none: black
    // The pixels to trace, y * width + x (a sparse reference's, docs/DESIGN.md section 15); none:
    // every pixel, row by row.
    const std::vector<uint32_t>* pixels = nullptr;
    int edge_spp = 0;  // paths of each pixel that straddles an edge (edge_sampling.h), spp elsewhere; 0: off
};

struct PathTracerResult {
    // Per traced pixel, in the order of PathTracerOptions::pixels (row by row without them):
    std::vector<dvec3> radiance;  // including emission seen directly
    std::vector<Color> emission;  // the emission seen directly
    uint64_t rays = 0;            // primary, bounce and shadow rays
    PixelSampling sampling;       // paths per pixel
};

// The ranks split the traced pixels; the result is complete on the root only, the ray count on every
// rank. Each pixel's samples are keyed by (seed, pixel), whichever pixels are traced with it: the
// same value for any thread or rank count, in a sparse reference or a whole image.
PathTracerResult render_path_traced(const RayTracer& tracer, const ImageCamera& camera,
                                    const PathTracerOptions& options, bool show_progress = true,
                                    const Ranks& ranks = Ranks::self());

}  // namespace mrcs
