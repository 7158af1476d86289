// LightSlice (Ou and Pellacini 2011), docs/DESIGN.md section 14: MRCS whose rows are slices of nearby
// gather points; the global clustering of their columns is refined per slice on the rows of the
// slice and its nearest slices, and each slice is shaded by its own representatives.
#pragma once

#include "mrcs/clustering.h"
#include "mrcs/row_sampling.h"

#include <array>
#include <vector>

namespace mrcs {

// The gather points split into slices of neighbours in position and normal.
struct Slicing {
    std::vector<uint32_t> slice_of_point;         // per gather point
    std::vector<std::vector<uint32_t>> points;    // per slice, in gather order
    std::vector<std::array<double, 6>> centre;    // per slice, the mean of its points' 6-D coordinates
};

// How much a unit of normal weighs against a scene diagonal of position in the slicing's 6-D space.
constexpr float kSliceNormalWeight = 0.5f;

// `slices` groups, split top-down at the median of the widest axis of each group's 6-D box
// (position / diagonal, shading normal x kSliceNormalWeight), sizes in proportion to the slices each
// half gets. Deterministic; every slice has a gather point (an Error if there are fewer points).
Slicing make_slices(const GatherPoints& gather, int slices, float diagonal);

// Per slice: itself, then its k nearest slices by 6-D centre (ties to the lower index), sorted by index.
std::vector<std::vector<uint32_t>> slice_neighbourhoods(const Slicing& slicing, int k);

struct LightSliceOptions {
    int slices = 256;         // S
    int neighbours = 8;       // k
    int slice_columns = 1800; // c_s: each slice's clusters after refinement, 2c by default (none when <= c)
    RowEstimator estimator = RowEstimator::Point;
    int block_samples = 4;    // block rows: gather points averaged per slice, 0 = all
    ClusteringOptions clustering;  // c and phase 1 of the global clustering
    uint64_t seed = 1;        // its own random choices: row points, centres, projections, representatives
};

// The gather points whose rows make each slice's row: one at random (point) or one from each of K
// strata of the slice's points in gather order (block), every one with K = 0 or K >= the slice.
std::vector<std::vector<uint32_t>> choose_slice_points(const Slicing& slicing, RowEstimator estimator,
                                                       int block_samples, uint64_t seed);

// The sampling weights of one slice's representatives: a cluster whose every column its local rows
// see is drawn by their local norms; one that holds columns they miss (local norm 0 but a global one)
// mixes in a tenth of the global norms, so that every column the global rows saw keeps a chance and
// the estimate stays unbiased.
std::vector<double> slice_weights(const std::vector<Cluster>& clusters, const std::vector<double>& local_norms,
                                  const std::vector<double>& global_norms);

struct LightSliceResult {
    FullRenderResult render;  // VPL light only
    Slicing slicing;
    ReducedMatrix matrix;     // R, 3S x n: rows 3s..3s+2 are slice s's
    std::vector<std::vector<uint32_t>> row_points;  // per slice, the gather points its row averages
    std::vector<double> norms;                      // R's column norms
    Clustering clustering;                          // the global one (on the root)
    std::vector<size_t> slice_clusters;             // per slice, its clusters after refinement (on the root)
    std::vector<std::vector<Representative>> representatives;  // per slice, sorted by column
    std::vector<std::vector<Vpl>> scaled_vpls;                 // per slice, its representatives scaled
    double rows_seconds = 0, clustering_seconds = 0, refinement_seconds = 0, columns_seconds = 0;
};

// Under several ranks: the ranks split the slices' rows and the column tiles; the root clusters and
// refines and sends every rank the slices' representatives. Matrix, norms and clusterings are
// complete on the root only; slicing, representatives, scaled VPLs and ray counts on every rank.
LightSliceResult render_lightslice(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                                   const LightSliceOptions& options, float clamp_distance, float diagonal,
                                   bool show_progress = true, const Ranks& ranks = Ranks::self());

}  // namespace mrcs
