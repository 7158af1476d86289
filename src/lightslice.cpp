#include "mrcs/lightslice.h"

#include "mrcs/report.h"
#include "mrcs/rng.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace mrcs {

namespace {

using Point6 = std::array<float, 6>;

// Splits points[begin, end) into `slices` slices, numbered from `first`.
void split_slices(const std::vector<Point6>& coords, std::vector<uint32_t>& points, size_t begin, size_t end,
                  int slices, uint32_t first, std::vector<uint32_t>& slice_of_point) {
    if (slices == 1) {
        for (size_t k = begin; k < end; ++k) slice_of_point[points[k]] = first;
        return;
    }
    Point6 lo, hi;
    lo.fill(std::numeric_limits<float>::infinity());
    hi.fill(-std::numeric_limits<float>::infinity());
    for (size_t k = begin; k < end; ++k)
        for (int a = 0; a < 6; ++a) {
            lo[a] = std::min(lo[a], coords[points[k]][a]);
            hi[a] = std::max(hi[a], coords[points[k]][a]);
        }
    int axis = 0;
    for (int a = 1; a < 6; ++a)
        if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const int left_slices = slices / 2;
    const size_t cut = begin + (end - begin) * static_cast<size_t>(left_slices) / static_cast<size_t>(slices);
    // Ties broken by index, so that the split is one and the same on every rank and thread count.
    std::nth_element(points.begin() + begin, points.begin() + cut, points.begin() + end, [&](uint32_t a, uint32_t b) {
        return coords[a][axis] < coords[b][axis] || (coords[a][axis] == coords[b][axis] && a < b);
    });
    split_slices(coords, points, begin, cut, left_slices, first, slice_of_point);
    split_slices(coords, points, cut, end, slices - left_slices, first + left_slices, slice_of_point);
}

double distance2(const std::array<double, 6>& a, const std::array<double, 6>& b) {
    double d = 0.0;
    for (int k = 0; k < 6; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
    return d;
}

}  // namespace

Slicing make_slices(const GatherPoints& g, int slices, float diagonal) {
    if (slices < 1) throw Error("--slices must be at least 1");
    if (static_cast<size_t>(slices) > g.size())
        throw Error("--slices " + std::to_string(slices) + " exceeds the " + std::to_string(g.size()) +
                    " gather points that receive light");
    std::vector<Point6> coords(g.size());
    for (size_t i = 0; i < g.size(); ++i) {
        const vec3 p = g.position[i] / diagonal, n = g.shading_normal[i] * kSliceNormalWeight;
        coords[i] = {p.x, p.y, p.z, n.x, n.y, n.z};
    }
    Slicing s;
    s.slice_of_point.assign(g.size(), 0);
    std::vector<uint32_t> points(g.size());
    std::iota(points.begin(), points.end(), 0u);
    split_slices(coords, points, 0, points.size(), slices, 0, s.slice_of_point);
    s.points.resize(static_cast<size_t>(slices));
    s.centre.assign(static_cast<size_t>(slices), {0, 0, 0, 0, 0, 0});
    for (uint32_t i = 0; i < g.size(); ++i) {
        const uint32_t k = s.slice_of_point[i];
        s.points[k].push_back(i);
        for (int a = 0; a < 6; ++a) s.centre[k][a] += coords[i][a];
    }
    for (size_t k = 0; k < s.points.size(); ++k)
        for (int a = 0; a < 6; ++a) s.centre[k][a] /= static_cast<double>(s.points[k].size());
    return s;
}

std::vector<std::vector<uint32_t>> slice_neighbourhoods(const Slicing& slicing, int k) {
    const size_t count = slicing.points.size();
    std::vector<std::vector<uint32_t>> out(count);
    tbb::parallel_for(size_t(0), count, [&](size_t s) {
        std::vector<std::pair<double, uint32_t>> by_distance;
        for (uint32_t t = 0; t < count; ++t)
            if (t != s) by_distance.push_back({distance2(slicing.centre[s], slicing.centre[t]), t});
        const size_t keep = std::min<size_t>(static_cast<size_t>(std::max(0, k)), by_distance.size());
        std::partial_sort(by_distance.begin(), by_distance.begin() + keep, by_distance.end());
        out[s].push_back(static_cast<uint32_t>(s));
        for (size_t i = 0; i < keep; ++i) out[s].push_back(by_distance[i].second);
        std::sort(out[s].begin(), out[s].end());
    });
    return out;
}

std::vector<std::vector<uint32_t>> choose_slice_points(const Slicing& slicing, RowEstimator estimator,
                                                       int block_samples, uint64_t seed) {
    std::vector<std::vector<uint32_t>> out(slicing.points.size());
    for (size_t s = 0; s < out.size(); ++s) {
        const std::vector<uint32_t>& points = slicing.points[s];
        const size_t m = points.size();
        Rng rng(hash_key(seed, 0x511ce, s));
        if (estimator == RowEstimator::Point) {
            out[s].push_back(points[rng.below(static_cast<uint32_t>(m))]);
        } else if (block_samples == 0 || static_cast<size_t>(block_samples) >= m) {
            out[s] = points;
        } else {
            const size_t k = static_cast<size_t>(block_samples);
            for (size_t u = 0; u < k; ++u) {
                const size_t a = u * m / k, b = std::max(a + 1, (u + 1) * m / k);
                out[s].push_back(points[a + rng.below(static_cast<uint32_t>(b - a))]);
            }
        }
    }
    return out;
}

std::vector<double> slice_weights(const std::vector<Cluster>& clusters, const std::vector<double>& local_norms,
                                  const std::vector<double>& global_norms) {
    constexpr double kGlobalShare = 0.1;
    std::vector<double> weights(local_norms.size(), 0.0);
    for (const Cluster& cluster : clusters) {
        double local = 0.0, global = 0.0;
        bool all_seen = true;
        for (uint32_t j : cluster) {
            local += local_norms[j];
            global += global_norms[j];
            all_seen = all_seen && local_norms[j] > 0.0;
        }
        for (uint32_t j : cluster)
            weights[j] = all_seen       ? local_norms[j]
                         : local > 0.0 ? (1.0 - kGlobalShare) * local_norms[j] / local + kGlobalShare * global_norms[j] / global
                                       : global_norms[j];
    }
    return weights;
}

LightSliceResult render_lightslice(const RayTracer& tracer, const GatherPoints& gather, const std::vector<Vpl>& vpls,
                                   const LightSliceOptions& options, float clamp_distance, float diagonal,
                                   bool show_progress, const Ranks& ranks) {
    LightSliceResult r;
    // The same keys as MRCS's (mrcs.cpp): rows 1, clustering 2, representatives 3; refinement 4.
    Stopwatch row_time;
    r.slicing = make_slices(gather, options.slices, diagonal);
    r.row_points = choose_slice_points(r.slicing, options.estimator, options.block_samples, hash_key(options.seed, 1));
    std::vector<std::vector<RowSample>> groups(r.row_points.size());
    for (size_t s = 0; s < groups.size(); ++s)
        for (uint32_t i : r.row_points[s]) groups[s].push_back({i, 1});
    r.matrix = reduce_rows(tracer, gather, vpls, groups, clamp_distance, show_progress, ranks);
    r.rows_seconds = row_time.seconds();

    const size_t slices = r.slicing.points.size();
    std::vector<Representative> flat;  // every slice's representatives, slice after slice
    std::vector<uint32_t> counts(slices, 0);
    if (ranks.root()) {
        Stopwatch cluster_time;
        ClusteringOptions clustering = options.clustering;
        clustering.seed = hash_key(options.seed, 2);
        r.norms = column_norms(r.matrix.R);
        r.clustering = cluster_columns(r.matrix.R, r.norms, clustering);
        r.clustering_seconds = cluster_time.seconds();

        Stopwatch refine_time;
        const std::vector<std::vector<uint32_t>> neighbourhoods = slice_neighbourhoods(r.slicing, options.neighbours);
        // R row-major for the local matrices' copies: a slice's rows are contiguous there, strided
        // (a cache miss an element) in R.
        const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> by_rows = r.matrix.R;
        r.representatives.resize(slices);
        r.slice_clusters.resize(slices);
        tbb::parallel_for(size_t(0), slices, [&](size_t s) {
            const std::vector<uint32_t>& rows = neighbourhoods[s];
            // A neighbourhood of every slice is R itself, and its norms R's.
            const bool whole = rows.size() == slices;
            Eigen::MatrixXf local;
            if (!whole) {
                local.resize(3 * static_cast<Eigen::Index>(rows.size()), by_rows.cols());
                for (size_t t = 0; t < rows.size(); ++t)
                    local.middleRows(3 * static_cast<Eigen::Index>(t), 3) = by_rows.middleRows(3 * rows[t], 3);
            }
            const Eigen::MatrixXf& L = whole ? r.matrix.R : local;
            const std::vector<double> local_norms = whole ? r.norms : column_norms(L);
            std::vector<Cluster> clusters = r.clustering.clusters;
            if (static_cast<size_t>(options.slice_columns) > clusters.size())
                split_costliest(L, local_norms, clusters, static_cast<size_t>(options.slice_columns),
                                hash_key(options.seed, 4, s));
            r.slice_clusters[s] = clusters.size();
            // Every slice draws with the same random numbers: where neighbouring slices weigh a
            // cluster alike they pick the same representative, and their border shows less.
            r.representatives[s] = pick_representatives(clusters, slice_weights(clusters, local_norms, r.norms),
                                                         hash_key(options.seed, 3));
        });
        for (size_t s = 0; s < slices; ++s) {
            counts[s] = static_cast<uint32_t>(r.representatives[s].size());
            flat.insert(flat.end(), r.representatives[s].begin(), r.representatives[s].end());
        }
        r.refinement_seconds = refine_time.seconds();
    }
    ranks.broadcast(counts);
    ranks.broadcast(flat);
    r.representatives.assign(slices, {});
    r.scaled_vpls.assign(slices, {});
    for (size_t s = 0, next = 0; s < slices; ++s)
        for (uint32_t k = 0; k < counts[s]; ++k, ++next) {
            const Representative& rep = flat[next];
            r.representatives[s].push_back(rep);
            Vpl v = vpls[rep.column];
            v.flux *= static_cast<float>(rep.scale);
            r.scaled_vpls[s].push_back(v);
        }

    Stopwatch column_time;
    r.render = render_light_sets(tracer, gather, r.scaled_vpls, r.slicing.slice_of_point, ShadingOptions{clamp_distance},
                                 show_progress, ranks);
    r.columns_seconds = column_time.seconds();
    return r;
}

}  // namespace mrcs
