#include "mrcs/mrcs.h"

#include "mrcs/report.h"
#include "mrcs/rng.h"

namespace mrcs {

MrcsResult render_mrcs(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                       const MrcsOptions& options, float clamp_distance, bool show_progress, const Ranks& ranks) {
    MrcsResult r;
    RowOptions rows = options.rows;
    rows.seed = hash_key(options.seed, 1);
    rows.clamp_distance = clamp_distance;
    ClusteringOptions clustering = options.clustering;
    clustering.seed = hash_key(options.seed, 2);

    Stopwatch row_time;
    r.matrix = sample_rows(tracer, gather, vpls, rows, show_progress, ranks);
    r.rows_seconds = row_time.seconds();

    Stopwatch cluster_time;
    if (ranks.root()) {
        r.norms = column_norms(r.matrix.R);
        r.clustering = cluster_columns(r.matrix.R, r.norms, clustering);
        r.representatives = pick_representatives(r.clustering.clusters, r.norms, hash_key(options.seed, 3));
    }
    ranks.broadcast(r.representatives);
    for (const Representative& rep : r.representatives) {
        Vpl v = vpls[rep.column];
        v.flux *= static_cast<float>(rep.scale);
        r.scaled_vpls.push_back(v);
    }
    r.clustering_seconds = cluster_time.seconds();

    Stopwatch column_time;
    r.render = render_full(tracer, gather, r.scaled_vpls, ShadingOptions{clamp_distance}, show_progress, ranks);
    r.columns_seconds = column_time.seconds();
    return r;
}

}  // namespace mrcs
