#include "mrcs/clustering.h"

#include "mrcs/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

namespace mrcs {
namespace {

// Non-negative random columns, as rows of A are, with a few zero columns.
Eigen::MatrixXf random_columns(int rows, int n, uint64_t seed, int zero_every = 0) {
    Rng rng(seed);
    Eigen::MatrixXf R(rows, n);
    for (int j = 0; j < n; ++j) {
        // Columns in a few families so that clustering has structure to find.
        const int family = j % 5;
        for (int i = 0; i < rows; ++i) R(i, j) = rng.uniform() * (i % 5 == family ? 4.0f : 0.3f);
        if (zero_every && j % zero_every == 0) R.col(j).setZero();
    }
    return R;
}

TEST(Clustering, CostClosedFormEqualsThePairwiseSum) {
    const Eigen::MatrixXf R = random_columns(30, 40, 7);
    const std::vector<double> norms = column_norms(R);
    for (size_t size : {1u, 2u, 5u, 17u, 40u}) {
        Cluster c(size);
        std::iota(c.begin(), c.end(), 0u);
        const double closed = cluster_cost(R, norms, c), pairwise = pairwise_cluster_cost(R, c);
        EXPECT_NEAR(closed, pairwise, 1e-9 * std::max(1.0, pairwise)) << size;
        if (size > 1) EXPECT_GT(closed, 0.0);
    }
}

TEST(Clustering, SplitFindsTheBestCutAlongTheProjection) {
    Rng rng(3);
    for (int trial = 0; trial < 50; ++trial) {
        const Eigen::MatrixXf R = random_columns(6, 9, 100 + trial);
        const std::vector<double> norms = column_norms(R);
        Cluster all(9);
        std::iota(all.begin(), all.end(), 0u);
        Eigen::VectorXd direction(6);
        for (int k = 0; k < 6; ++k) direction[k] = rng.uniform() - 0.5;
        const auto [left, right] = split_cluster(R, norms, all, direction);
        ASSERT_FALSE(left.empty());
        ASSERT_FALSE(right.empty());
        const double found = pairwise_cluster_cost(R, left) + pairwise_cluster_cost(R, right);
        // Brute force: every cut of the columns sorted by projection.
        Cluster sorted = all;
        std::sort(sorted.begin(), sorted.end(), [&](uint32_t a, uint32_t b) {
            return R.col(a).cast<double>().dot(direction) < R.col(b).cast<double>().dot(direction);
        });
        double best = 1e300;
        for (size_t cut = 1; cut < sorted.size(); ++cut)
            best = std::min(best, pairwise_cluster_cost(R, Cluster(sorted.begin(), sorted.begin() + cut)) +
                                      pairwise_cluster_cost(R, Cluster(sorted.begin() + cut, sorted.end())));
        EXPECT_NEAR(found, best, 1e-9 * best) << "trial " << trial;
    }
}

TEST(Clustering, EveryPhase1MethodPartitionsTheNonZeroColumnsIntoCClusters) {
    const Eigen::MatrixXf R = random_columns(24, 500, 11, 10);
    const std::vector<double> norms = column_norms(R);
    for (Phase1Method method : {Phase1Method::Sampling, Phase1Method::Farthest, Phase1Method::Uniform}) {
        ClusteringOptions o;
        o.columns = 60;
        o.phase1_method = method;
        const Clustering c = cluster_columns(R, norms, o);
        EXPECT_EQ(c.dropped_columns, 50u);
        EXPECT_EQ(c.clusters.size(), 60u);
        EXPECT_EQ(c.phase1_clusters + c.phase2_clusters, 60u);
        EXPECT_LE(c.phase1_clusters, 40u);  // round(2c/3)
        std::vector<int> seen(R.cols(), 0);
        for (const Cluster& k : c.clusters)
            for (uint32_t j : k) ++seen[j];
        for (Eigen::Index j = 0; j < R.cols(); ++j) EXPECT_EQ(seen[j], norms[j] > 0 ? 1 : 0) << j;
    }
}

TEST(Clustering, SplittingLowersTheTotalCost) {
    const Eigen::MatrixXf R = random_columns(24, 400, 5);
    const std::vector<double> norms = column_norms(R);
    double previous = 1e300;
    for (int c : {1, 10, 50, 200}) {
        ClusteringOptions o;
        o.columns = c;
        o.phase1 = 0;
        double total = 0.0;
        for (const Cluster& k : cluster_columns(R, norms, o).clusters) total += cluster_cost(R, norms, k);
        EXPECT_LT(total, previous) << c;
        previous = total;
    }
}

TEST(Clustering, RepresentativesAreDrawnInProportionToTheirNorm) {
    // One cluster of three columns with norms 1, 2, 5: picked 1/8, 2/8, 5/8 of the time,
    // and the scaled flux Phi_j . 8 / ||rho_j|| is right on average.
    Eigen::MatrixXf R = Eigen::MatrixXf::Zero(1, 3);
    R << 1.0f, 2.0f, 5.0f;
    const std::vector<double> norms = column_norms(R);
    Clustering c;
    c.clusters = {{0, 1, 2}};
    std::vector<int> count(3, 0);
    double mean_scale = 0.0;
    const int trials = 40000;
    for (int s = 0; s < trials; ++s) {
        const Representative r = pick_representatives(c.clusters, norms, s)[0];
        ++count[r.column];
        EXPECT_NEAR(r.scale, 8.0 / norms[r.column], 1e-12);
        mean_scale += r.scale / trials;
    }
    EXPECT_NEAR(count[0] / double(trials), 1.0 / 8, 0.01);
    EXPECT_NEAR(count[1] / double(trials), 2.0 / 8, 0.01);
    EXPECT_NEAR(count[2] / double(trials), 5.0 / 8, 0.01);
    // E[scale] = sum_j p_j . 8/||rho_j|| = number of columns.
    EXPECT_NEAR(mean_scale, 3.0, 0.05);
}

}  // namespace
}  // namespace mrcs
