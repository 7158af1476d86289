// --method mrcs (docs/DESIGN.md section 4): Matrix Row-Column Sampling, with --seeds K estimates on the
// same VPLs measured against the full render.
#pragma once

#include "mrcs/clustering.h"
#include "mrcs/method.h"
#include "mrcs/row_sampling.h"

namespace mrcs {

const MethodEntry& mrcs_method();

// The flags the random baseline takes from MRCS: the column budget and the seed of its own choices.
const MethodFlag& columns_flag();
const MethodFlag& mrcs_seed_flag();
// --mrcs-seed, else --seed.
uint64_t mrcs_seed(const RenderSettings& settings);

// The flags LightSlice (docs/DESIGN.md section 14) takes from MRCS: phase 1, the row estimator and --seeds.
const MethodFlag& phase1_flag();
const MethodFlag& phase1_method_flag();
const MethodFlag& row_estimator_flag();
const MethodFlag& block_samples_flag();
const MethodFlag& seeds_flag();

// --columns, --phase1 and --phase1-method (the seed is the caller's).
ClusteringOptions clustering_options(const RenderSettings& settings);
struct RowChoice {
    RowEstimator estimator = RowEstimator::Point;
    int block_samples = 4;  // block estimator: samples per row, 0 = all
};
RowChoice row_choice(const RenderSettings& settings);
// MRCS's reduced matrix and clustering (Python's reduced_matrix): what --rows-out and --clusters-out
// write, kept as the extra kReducedMatrixExtra where RenderOutputs::keep names it.
struct ReducedMatrixData {
    size_t blocks = 0, vpls = 0;
    std::vector<float> rows;   // blocks x VPLs x RGB, the layout of A
    nlohmann::json clusters;  // cluster_of_vpl, representatives, row_pixels, column_norms
};
constexpr const char* kReducedMatrixExtra = "reduced_matrix";

// --seeds, refused with --bias-compensation.
int seed_count(const RenderSettings& settings);
// Those flags, resolved, for Method::parameters.
nlohmann::json shared_parameters(const ClusteringOptions& clustering, const RowChoice& rows, uint64_t seed);

}  // namespace mrcs
