// MRCS column clustering (docs/DESIGN.md section 4.2-4.5): phase 1 makes c1 clusters, phase 2 splits
// the costliest until there are c, and each cluster is represented by one scaled column.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace mrcs {

enum class Phase1Method { Sampling, Farthest, Uniform };

struct ClusteringOptions {
    int columns = 900;  // c
    int phase1 = -1;    // c1; -1 = round(2c/3)
    Phase1Method phase1_method = Phase1Method::Sampling;
    uint64_t seed = 1;

    int phase1_clusters() const;
};

using Cluster = std::vector<uint32_t>;  // column indices

// ||rho_j|| of every column, in double.
std::vector<double> column_norms(const Eigen::MatrixXf& R);
// cost(C) = (sum ||rho_i||)^2 - ||sum rho_i||^2, and the same as the pairwise sum
// sum_{i,j in C} ||rho_i|| ||rho_j|| - rho_i . rho_j (for tests).
double cluster_cost(const Eigen::MatrixXf& R, const std::vector<double>& norms, const Cluster& cluster);
double pairwise_cluster_cost(const Eigen::MatrixXf& R, const Cluster& cluster);

// Splits a cluster along `direction`: the columns sorted by rho . direction, cut where
// cost(left) + cost(right) is smallest (one sweep with running sums).
std::pair<Cluster, Cluster> split_cluster(const Eigen::MatrixXf& R, const std::vector<double>& norms,
                                          const Cluster& cluster, const Eigen::VectorXd& direction);

struct Clustering {
    std::vector<Cluster> clusters;
    size_t phase1_clusters = 0, phase2_clusters = 0;  // clusters made by each phase
    size_t dropped_columns = 0;                        // ||rho_j|| = 0
};

// Phase 2 (section 4.4): splits the costliest of `clusters` along a random direction until there
// are `target` or none has a cost left; returns the splits made. MRCS runs it on R after phase 1,
// LightSlice on each slice's local matrix from the global clusters.
size_t split_costliest(const Eigen::MatrixXf& R, const std::vector<double>& norms, std::vector<Cluster>& clusters,
                       size_t target, uint64_t seed);

// Phases 1 and 2. Deterministic for a given seed, whatever the thread count.
Clustering cluster_columns(const Eigen::MatrixXf& R, const std::vector<double>& norms, const ClusteringOptions& options);

struct Representative {
    uint32_t column;
    double scale;  // sum over the cluster of ||rho|| / ||rho_column||
};

// One column per cluster, drawn in proportion to `norms` (MRCS: the column norms; LightSlice: a
// slice's sampling weights); sorted by column.
std::vector<Representative> pick_representatives(const std::vector<Cluster>& clusters, const std::vector<double>& norms,
                                                 uint64_t seed);

}  // namespace mrcs
