// K-means for the dictionary's per-bin clustering (paper Algorithm 1 "Representative Selection").
//
//   points     (N, D) float32 row-major (one flattened history or future per row)
//   centroids  (K, D) double  row-major
//   labels     (N)    cluster of each point
//
// Seeding is greedy k-means++ (Arthur & Vassilvitskii; 2 + floor(ln K) candidates per centre, the
// one that lowers the potential most is kept, as scikit-learn does) from an explicit Rng.
// Lloyd then follows scikit-learn's `lloyd` algorithm step for step, so that both give the same
// result from the same initial centroids:
//   - each iteration assigns every point to its nearest centroid (ties: lowest cluster index) and
//     moves each centroid to the mean of its points;
//   - an empty cluster takes the point farthest from its assigned centroid (ties: lowest point
//     index), which is removed from its old cluster's mean (scikit-learn's relocation);
//   - it stops when the labels did not change (strict convergence), or when the summed squared
//     centroid shift is <= tolerance · mean per-dimension variance of the points, or after
//     max_iterations; unless strictly converged, labels are reassigned to the final centroids.
// As scikit-learn, Lloyd runs on the points centred by their mean (float32). A point's centroid
// is the one with the largest x·c − ½||c||² in float32 (ties: lowest cluster); Hamerly's
// triangle-inequality bounds skip the points whose centroid provably cannot change, and the
// per-cluster sums (double) follow the points that moved, so late iterations touch few points.
// The labels are exactly those of scoring every point in every iteration.
#pragma once

#include "core/tensor/random.h"

#include <cstdint>
#include <vector>

namespace up {

struct KMeansConfig {
  int n_clusters = 2;
  int max_iterations = 300;
  double tolerance = 1e-4;  // relative to the mean per-dimension variance, as scikit-learn's tol
};

struct KMeansResult {
  std::vector<double> centroids;  // (K, D)
  std::vector<int32_t> labels;    // (N)
  int iterations = 0;             // Lloyd iterations run
  bool strictly_converged = false;
};

// Needs N >= K >= 1; returns (K, D) initial centroids (copies of chosen points).
std::vector<double> kmeans_plus_plus(const float* points, int64_t n, int64_t d, int k, Rng& rng);

// Needs N >= K and initial_centroids of size K·D.
KMeansResult lloyd_kmeans(const float* points, int64_t n, int64_t d, const std::vector<double>& initial_centroids,
                          const KMeansConfig& config);

}  // namespace up
