#include "mrcs/clustering.h"

#include "mrcs/common.h"
#include "mrcs/rng.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>

#include <algorithm>
#include <numeric>
#include <queue>

namespace mrcs {

namespace {

constexpr Eigen::Index kColumnBlock = 2048;

// Gaussian via Box-Muller, for isotropic random directions.
double gaussian(Rng& rng) {
    const double u1 = 1.0 - rng.uniform_double(), u2 = rng.uniform_double();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

// For every column i in `columns`: argmin_k weight_k . d(centre_k, rho_i), with
// d(x, y) = ||x|| ||y|| - x . y, the dot products as one matrix product per block of columns.
std::vector<uint32_t> assign_to_centres(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                        const std::vector<uint32_t>& columns, const std::vector<uint32_t>& centres,
                                        const std::vector<double>& weights) {
    const Eigen::Index k = static_cast<Eigen::Index>(centres.size()), rows = R.rows();
    Eigen::MatrixXf C(rows, k);
    Eigen::VectorXf centre_norm(k), w(k);
    for (Eigen::Index c = 0; c < k; ++c) {
        C.col(c) = R.col(centres[c]);
        centre_norm[c] = static_cast<float>(norms[centres[c]]);
        w[c] = static_cast<float>(weights[c]);
    }
    std::vector<uint32_t> assignment(columns.size());
    const Eigen::Index blocks = (static_cast<Eigen::Index>(columns.size()) + kColumnBlock - 1) / kColumnBlock;
    tbb::parallel_for(Eigen::Index(0), blocks, [&](Eigen::Index b) {
        const Eigen::Index begin = b * kColumnBlock;
        const Eigen::Index count = std::min<Eigen::Index>(kColumnBlock, static_cast<Eigen::Index>(columns.size()) - begin);
        Eigen::MatrixXf block(rows, count);
        for (Eigen::Index i = 0; i < count; ++i) block.col(i) = R.col(columns[begin + i]);
        const Eigen::MatrixXf dots = C.transpose() * block;  // k x count
        for (Eigen::Index i = 0; i < count; ++i) {
            const float ni = static_cast<float>(norms[columns[begin + i]]);
            float best = std::numeric_limits<float>::infinity();
            uint32_t best_k = 0;
            for (Eigen::Index c = 0; c < k; ++c) {
                const float d = w[c] * std::max(0.0f, centre_norm[c] * ni - dots(c, i));
                if (d < best) best = d, best_k = static_cast<uint32_t>(c);
            }
            assignment[begin + i] = best_k;
        }
    });
    return assignment;
}

std::vector<Cluster> group(const std::vector<uint32_t>& columns, const std::vector<uint32_t>& assignment, size_t k) {
    std::vector<Cluster> clusters(k);
    for (size_t i = 0; i < columns.size(); ++i) clusters[assignment[i]].push_back(columns[i]);
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(), [](const Cluster& c) { return c.empty(); }),
                   clusters.end());
    return clusters;
}

// The paper's clustering by sampling: centres drawn with replacement in proportion to
// alpha_i = sum_j d(rho_i, rho_j); a centre drawn t times weighs t / (c1 p).
std::vector<Cluster> phase1_sampling(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                     const std::vector<uint32_t>& columns, int c1, Rng& rng) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(R.rows());
    double norm_sum = 0.0;
    for (uint32_t j : columns) {
        sum += R.col(j).cast<double>();
        norm_sum += norms[j];
    }
    std::vector<double> cdf(columns.size());
    double total = 0.0;
    for (size_t i = 0; i < columns.size(); ++i) {
        const double alpha = std::max(0.0, norms[columns[i]] * norm_sum - R.col(columns[i]).cast<double>().dot(sum));
        cdf[i] = total += alpha;
    }
    const bool uniform = !(total > 0.0);
    std::vector<uint32_t> draws(columns.size(), 0);
    for (int t = 0; t < c1; ++t) {
        size_t i;
        if (uniform) {
            i = rng.below(static_cast<uint32_t>(columns.size()));
        } else {
            const double u = rng.uniform_double() * total;
            i = std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), cdf.size() - 1);
        }
        ++draws[i];
    }
    std::vector<uint32_t> centres;
    std::vector<double> weights;
    for (size_t i = 0; i < columns.size(); ++i)
        if (draws[i]) {
            const double p = uniform ? 1.0 / columns.size() : (cdf[i] - (i ? cdf[i - 1] : 0.0)) / total;
            centres.push_back(columns[i]);
            weights.push_back(draws[i] / (c1 * p));
        }
    return group(columns, assign_to_centres(R, norms, columns, centres, weights), centres.size());
}

// The report's phase 1: each next centre is the column farthest (in summed d) from those chosen.
std::vector<Cluster> phase1_farthest(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                     const std::vector<uint32_t>& columns, int c1, Rng& rng) {
    const size_t m = columns.size();
    std::vector<double> summed(m, 0.0);
    std::vector<char> chosen(m, 0);
    std::vector<uint32_t> centres;
    size_t next = rng.below(static_cast<uint32_t>(m));
    const size_t blocks = (m + kColumnBlock - 1) / kColumnBlock;
    for (int t = 0; t < c1; ++t) {
        chosen[next] = 1;
        centres.push_back(columns[next]);
        const Eigen::VectorXf centre = R.col(columns[next]);
        const double centre_norm = norms[columns[next]];
        tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
            for (size_t i = b * kColumnBlock; i < std::min(m, (b + 1) * kColumnBlock); ++i)
                summed[i] += std::max(0.0, centre_norm * norms[columns[i]] - static_cast<double>(centre.dot(R.col(columns[i]))));
        });
        double best = -1.0;
        for (size_t i = 0; i < m; ++i)
            if (!chosen[i] && summed[i] > best) best = summed[i], next = i;
        if (best < 0.0) break;  // every column is a centre
    }
    return group(columns, assign_to_centres(R, norms, columns, centres, std::vector<double>(centres.size(), 1.0)),
                 centres.size());
}

// The report's simplified phase 1: distinct centres uniformly at random.
std::vector<Cluster> phase1_uniform(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                    const std::vector<uint32_t>& columns, int c1, Rng& rng) {
    std::vector<uint32_t> pool = columns;
    const size_t k = std::min<size_t>(c1, pool.size());
    for (size_t i = 0; i < k; ++i) std::swap(pool[i], pool[i + rng.below(static_cast<uint32_t>(pool.size() - i))]);
    pool.resize(k);
    return group(columns, assign_to_centres(R, norms, columns, pool, std::vector<double>(k, 1.0)), k);
}

}  // namespace

int ClusteringOptions::phase1_clusters() const {
    const int c1 = phase1 >= 0 ? phase1 : static_cast<int>(std::lround(2.0 * columns / 3.0));
    return std::min(c1, columns);
}

std::vector<double> column_norms(const Eigen::MatrixXf& R) {
    std::vector<double> norms(R.cols());
    for (Eigen::Index j = 0; j < R.cols(); ++j) norms[j] = R.col(j).cast<double>().norm();
    return norms;
}

double cluster_cost(const Eigen::MatrixXf& R, const std::vector<double>& norms, const Cluster& cluster) {
    if (cluster.size() < 2) return 0.0;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(R.rows());
    double norm_sum = 0.0;
    for (uint32_t j : cluster) {
        sum += R.col(j).cast<double>();
        norm_sum += norms[j];
    }
    return std::max(0.0, norm_sum * norm_sum - sum.squaredNorm());
}

double pairwise_cluster_cost(const Eigen::MatrixXf& R, const Cluster& cluster) {
    double cost = 0.0;
    for (uint32_t i : cluster)
        for (uint32_t j : cluster) {
            const Eigen::VectorXd a = R.col(i).cast<double>(), b = R.col(j).cast<double>();
            cost += a.norm() * b.norm() - a.dot(b);
        }
    return cost;
}

std::pair<Cluster, Cluster> split_cluster(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                          const Cluster& cluster, const Eigen::VectorXd& direction) {
    const size_t m = cluster.size();
    std::vector<std::pair<double, uint32_t>> order(m);
    for (size_t i = 0; i < m; ++i) order[i] = {R.col(cluster[i]).cast<double>().dot(direction), cluster[i]};
    std::sort(order.begin(), order.end());

    Eigen::VectorXd total = Eigen::VectorXd::Zero(R.rows());
    double total_norm = 0.0;
    for (uint32_t j : cluster) {
        total += R.col(j).cast<double>();
        total_norm += norms[j];
    }
    const double total_sq = total.squaredNorm();
    Eigen::VectorXd left = Eigen::VectorXd::Zero(R.rows());
    double left_norm = 0.0, left_sq = 0.0, total_dot_left = 0.0;
    double best = std::numeric_limits<double>::infinity();
    size_t cut = 1;
    Eigen::VectorXd x(R.rows());  // one buffer: this sweep runs for every split of every slice
    for (size_t k = 1; k < m; ++k) {
        x = R.col(order[k - 1].second).cast<double>();
        left_sq += 2.0 * left.dot(x) + x.squaredNorm();
        total_dot_left += total.dot(x);
        left += x;
        left_norm += norms[order[k - 1].second];
        const double right_norm = total_norm - left_norm;
        const double right_sq = total_sq - 2.0 * total_dot_left + left_sq;
        const double cost = (left_norm * left_norm - left_sq) + (right_norm * right_norm - right_sq);
        if (cost < best) best = cost, cut = k;
    }
    std::pair<Cluster, Cluster> halves;
    for (size_t i = 0; i < m; ++i) (i < cut ? halves.first : halves.second).push_back(order[i].second);
    return halves;
}

Clustering cluster_columns(const Eigen::MatrixXf& R, const std::vector<double>& norms, const ClusteringOptions& options) {
    if (options.columns < 1) throw Error("--columns must be at least 1");
    Clustering result;
    std::vector<uint32_t> columns;
    for (size_t j = 0; j < norms.size(); ++j) {
        if (norms[j] > 0.0) columns.push_back(static_cast<uint32_t>(j));
        else ++result.dropped_columns;
    }
    if (columns.empty()) return result;
    const size_t c = static_cast<size_t>(options.columns);
    if (c >= columns.size()) {
        // As many clusters as columns: each its own, which makes MRCS the full render.
        for (uint32_t j : columns) result.clusters.push_back({j});
        result.phase1_clusters = result.clusters.size();
        return result;
    }

    Rng rng(hash_key(options.seed, 0xc1));
    const int c1 = options.phase1_clusters();
    if (c1 <= 1) {
        result.clusters.push_back(columns);
    } else {
        switch (options.phase1_method) {
        case Phase1Method::Sampling: result.clusters = phase1_sampling(R, norms, columns, c1, rng); break;
        case Phase1Method::Farthest: result.clusters = phase1_farthest(R, norms, columns, c1, rng); break;
        case Phase1Method::Uniform: result.clusters = phase1_uniform(R, norms, columns, c1, rng); break;
        }
    }
    result.phase1_clusters = result.clusters.size();

    result.phase2_clusters = split_costliest(R, norms, result.clusters, c, hash_key(options.seed, 0xc2));
    return result;
}

size_t split_costliest(const Eigen::MatrixXf& R, const std::vector<double>& norms, std::vector<Cluster>& clusters,
                       size_t target, uint64_t seed) {
    using Entry = std::pair<double, size_t>;  // cost, cluster index; ties go to the lower index
    auto later = [](const Entry& a, const Entry& b) { return a.first < b.first || (a.first == b.first && a.second > b.second); };
    std::priority_queue<Entry, std::vector<Entry>, decltype(later)> queue(later);
    for (size_t i = 0; i < clusters.size(); ++i) queue.push({cluster_cost(R, norms, clusters[i]), i});
    Rng rng(seed);
    size_t splits = 0;
    while (clusters.size() < target && !queue.empty()) {
        const auto [cost, index] = queue.top();
        if (!(cost > 0.0)) break;
        queue.pop();
        Eigen::VectorXd direction(R.rows());
        for (Eigen::Index k = 0; k < direction.size(); ++k) direction[k] = gaussian(rng);
        auto [left, right] = split_cluster(R, norms, clusters[index], direction);
        clusters[index] = std::move(left);
        clusters.push_back(std::move(right));
        queue.push({cluster_cost(R, norms, clusters[index]), index});
        queue.push({cluster_cost(R, norms, clusters.back()), clusters.size() - 1});
        ++splits;
    }
    return splits;
}

std::vector<Representative> pick_representatives(const std::vector<Cluster>& clusters, const std::vector<double>& norms,
                                                 uint64_t seed) {
    std::vector<Representative> reps;
    for (size_t k = 0; k < clusters.size(); ++k) {
        const Cluster& cluster = clusters[k];
        double total = 0.0;
        for (uint32_t j : cluster) total += norms[j];
        Rng rng(hash_key(seed, 0xe9, k));
        double u = rng.uniform_double() * total;
        uint32_t pick = cluster.back();
        for (uint32_t j : cluster) {
            if (u < norms[j]) {
                pick = j;
                break;
            }
            u -= norms[j];
        }
        reps.push_back({pick, total / norms[pick]});  // exactly 1 for a single column
    }
    std::sort(reps.begin(), reps.end(), [](const Representative& a, const Representative& b) { return a.column < b.column; });
    return reps;
}

}  // namespace mrcs
