// Matrix Row-Column Sampling (Hasan et al. 2007), docs/DESIGN.md section 4: rows of A sampled at r
// pixel blocks, columns clustered, and the image rendered from one scaled VPL per cluster.
#pragma once

#include "mrcs/clustering.h"
#include "mrcs/row_sampling.h"

namespace mrcs {

struct MrcsOptions {
    RowOptions rows;
    ClusteringOptions clustering;
    uint64_t seed = 1;  // MRCS's own random choices: row pixels, centres, projections, representatives
};

struct MrcsResult {
    FullRenderResult render;  // the image from the representatives, VPL light only
    ReducedMatrix matrix;
    std::vector<double> norms;
    Clustering clustering;
    std::vector<Representative> representatives;
    std::vector<Vpl> scaled_vpls;  // the representatives with their scaled flux, in VPL order
    double rows_seconds = 0, clustering_seconds = 0, columns_seconds = 0;
};

// Under several ranks: they split the row blocks and the column tiles; the root clusters and
// sends every rank the representatives. The matrix, norms, clustering and image are complete on
// the root only; representatives, scaled VPLs and ray counts on every rank.
MrcsResult render_mrcs(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                       const MrcsOptions& options, float clamp_distance, bool show_progress = true,
                       const Ranks& ranks = Ranks::self());

}  // namespace mrcs
