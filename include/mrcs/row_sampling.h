// MRCS rows (docs/DESIGN.md section 4.1): the image split into r near-square blocks, one row of A per
// block, from one random pixel (point) or the mean of K stratified pixels (block).
#pragma once

#include "mrcs/full_renderer.h"
#include "mrcs/pixel_blocks.h"

#include <Eigen/Core>

#include <vector>

namespace mrcs {

enum class RowEstimator { Point, Block };

struct RowOptions {
    int rows = 300;
    RowEstimator estimator = RowEstimator::Point;
    int block_samples = 4;  // block estimator: pixels per block, 0 = every pixel
    uint64_t seed = 1;
    float clamp_distance = 0.0f;
};

// The pixels whose rows are averaged for each block: one for point, K stratified for block.
std::vector<std::vector<uint32_t>> choose_row_pixels(const std::vector<PixelBlock>& blocks, int width,
                                                     const RowOptions& options);

struct ReducedMatrix {
    Eigen::MatrixXf R;  // 3r x n, RGB stacked: rows 3b, 3b+1, 3b+2 belong to block b
    std::vector<std::vector<uint32_t>> pixels;  // the pixels averaged into each block's row
    uint64_t shadow_rays = 0;
};

// Gather points [first, first + count) whose rows are summed into one sample: a pixel's, or one point.
struct RowSample {
    uint32_t first = 0, count = 0;
};

// The sample's row of A: out[3j + c] = sum over its gather points of A_ij (channel c), with
// visibility, traced as incoherent streams (rtcOccluded1M). Returns the rays traced.
uint64_t sample_row(const RayTracer& tracer, const GatherPoints& gather, RowSample sample, const std::vector<Vpl>& vpls,
                    float clamp2, float* out);

// sample_row of a pixel's gather points.
uint64_t pixel_row(const RayTracer& tracer, const GatherPoints& gather, uint32_t pixel, const std::vector<Vpl>& vpls,
                   float clamp2, float* out);

// R from groups of samples: group b's row (rows 3b..3b+2) is the mean of its samples' rows. MRCS's
// groups are its blocks' pixels, LightSlice's its slices' gather points. The ranks split the
// groups; R is complete on the root only, the ray count on every rank; `pixels` is left empty.
ReducedMatrix reduce_rows(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                          const std::vector<std::vector<RowSample>>& groups, float clamp_distance,
                          bool show_progress = true, const Ranks& ranks = Ranks::self());

// MRCS's rows: reduce_rows over the blocks' chosen pixels.
ReducedMatrix sample_rows(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                          const RowOptions& options, bool show_progress = true, const Ranks& ranks = Ranks::self());

}  // namespace mrcs
