#include "core/dictionary/kmeans.h"

#include "core/tensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace up {
namespace {

using RowMatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double uniform_double(Rng& rng) { return static_cast<double>(rng.next_u64() >> 11) * (1.0 / 9007199254740992.0); }

double squared_distance(const float* x, const double* c, int64_t d) {
  double s = 0;
  for (int64_t j = 0; j < d; ++j) {
    const double diff = static_cast<double>(x[j]) - c[j];
    s += diff * diff;
  }
  return s;
}

// Index of the first cumulative value >= target, clipped to N-1 (numpy's searchsorted, as
// scikit-learn's k-means++ uses it).
int64_t sample_by_potential(const std::vector<double>& cumulative, double target) {
  const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), target);
  return std::min<int64_t>(it - cumulative.begin(), static_cast<int64_t>(cumulative.size()) - 1);
}

void check_sizes(int64_t n, int64_t d, int k, const char* where) {
  if (k < 1 || d < 1 || n < k)
    throw std::invalid_argument(std::string(where) + ": needs N >= K >= 1 and D >= 1, got N=" + std::to_string(n) +
                                " K=" + std::to_string(k) + " D=" + std::to_string(d));
}

// Mean over dimensions of the per-dimension variance of the points (scikit-learn's _tolerance).
double mean_variance(const float* points, int64_t n, int64_t d) {
  std::vector<double> mean(d, 0.0), sq(d, 0.0);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) mean[j] += points[i * d + j];
  for (double& m : mean) m /= static_cast<double>(n);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) {
      const double diff = points[i * d + j] - mean[j];
      sq[j] += diff * diff;
    }
  return std::accumulate(sq.begin(), sq.end(), 0.0) / static_cast<double>(n * d);
}

// One assignment pass: labels (N) of the nearest centroid, per-cluster sums (K, D) and counts (K).
void assign_and_accumulate(ConstMatrixMap points, const RowMatrixD& centroids, std::vector<int32_t>& labels,
                           RowMatrixD* sums, std::vector<int64_t>* counts) {
  constexpr int64_t kChunkRows = 256;
  const int64_t n = points.rows(), k = centroids.rows();
  const RowMatrix centroids_f = centroids.cast<float>();                 // (K, D)
  const Eigen::RowVectorXf half_norms = 0.5f * centroids_f.rowwise().squaredNorm().transpose();  // (K)
  RowMatrix scores(kChunkRows, k);                                       // (chunk, K) x·c − ½||c||²
  for (int64_t begin = 0; begin < n; begin += kChunkRows) {
    const int64_t rows = std::min(kChunkRows, n - begin);
    scores.topRows(rows).noalias() = points.middleRows(begin, rows) * centroids_f.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      int32_t best = 0;
      float best_score = scores(r, 0) - half_norms(0);
      for (int64_t c = 1; c < k; ++c) {
        const float s = scores(r, c) - half_norms(c);
        if (s > best_score) best_score = s, best = static_cast<int32_t>(c);
      }
      labels[begin + r] = best;
      if (sums) {
        sums->row(best) += points.row(begin + r).cast<double>();
        ++(*counts)[best];
      }
    }
  }
}

// scikit-learn's _relocate_empty_clusters_dense: each empty cluster takes the point farthest from
// the centroid it was assigned to (before this iteration's update).
void relocate_empty_clusters(ConstMatrixMap points, const RowMatrixD& old_centroids, const std::vector<int32_t>& labels,
                             RowMatrixD& sums, std::vector<int64_t>& counts) {
  std::vector<int64_t> empty;
  for (int64_t c = 0; c < static_cast<int64_t>(counts.size()); ++c)
    if (counts[c] == 0) empty.push_back(c);
  if (empty.empty()) return;
  const int64_t n = points.rows(), d = points.cols();
  std::vector<double> distance(n);
  for (int64_t i = 0; i < n; ++i) distance[i] = squared_distance(points.data() + i * d, old_centroids.data() + labels[i] * d, d);
  std::vector<int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return distance[a] > distance[b]; });
  for (size_t e = 0; e < empty.size() && e < order.size(); ++e) {
    const int64_t point = order[e], to = empty[e], from = labels[point];
    sums.row(from) -= points.row(point).cast<double>();
    sums.row(to) = points.row(point).cast<double>();
    --counts[from];
    counts[to] = 1;
  }
}

}  // namespace

std::vector<double> kmeans_plus_plus(const float* points, int64_t n, int64_t d, int k, Rng& rng) {
  check_sizes(n, d, k, "kmeans_plus_plus");
  std::vector<double> centroids(static_cast<size_t>(k * d));
  auto set_centroid = [&](int c, int64_t point) {
    for (int64_t j = 0; j < d; ++j) centroids[c * d + j] = points[point * d + j];
  };
  set_centroid(0, static_cast<int64_t>(rng.below(static_cast<uint64_t>(n))));
  std::vector<double> closest(n), candidate_distance(n), cumulative(n);  // (N) each
  for (int64_t i = 0; i < n; ++i) closest[i] = squared_distance(points + i * d, centroids.data(), d);
  const int trials = 2 + static_cast<int>(std::log(static_cast<double>(k)));
  for (int c = 1; c < k; ++c) {
    std::partial_sum(closest.begin(), closest.end(), cumulative.begin());
    const double potential = cumulative.back();
    int64_t best_point = -1;
    double best_potential = std::numeric_limits<double>::infinity();
    std::vector<double> best_closest;
    for (int t = 0; t < trials; ++t) {
      const int64_t candidate = sample_by_potential(cumulative, uniform_double(rng) * potential);
      const std::vector<double> candidate_row(points + candidate * d, points + (candidate + 1) * d);  // (D)
      double candidate_potential = 0;
      for (int64_t i = 0; i < n; ++i) {
        candidate_distance[i] = std::min(closest[i], squared_distance(points + i * d, candidate_row.data(), d));
        candidate_potential += candidate_distance[i];
      }
      if (candidate_potential < best_potential) {
        best_potential = candidate_potential, best_point = candidate, best_closest = candidate_distance;
      }
    }
    set_centroid(c, best_point);
    closest = std::move(best_closest);
  }
  return centroids;
}

KMeansResult lloyd_kmeans(const float* points_data, int64_t n, int64_t d, const std::vector<double>& initial_centroids,
                          const KMeansConfig& config) {
  const int k = config.n_clusters;
  check_sizes(n, d, k, "lloyd_kmeans");
  if (static_cast<int64_t>(initial_centroids.size()) != k * d)
    throw std::invalid_argument("lloyd_kmeans: initial centroids must be (K, D)");
  const ConstMatrixMap points(points_data, n, d);
  const double tolerance = config.tolerance * mean_variance(points_data, n, d);

  KMeansResult result;
  RowMatrixD centroids = Eigen::Map<const RowMatrixD>(initial_centroids.data(), k, d);  // (K, D)
  RowMatrixD sums(k, d);                                                              // (K, D)
  std::vector<int64_t> counts(k);
  result.labels.assign(n, -1);
  std::vector<int32_t> previous_labels(n, -1);
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    sums.setZero();
    std::fill(counts.begin(), counts.end(), 0);
    assign_and_accumulate(points, centroids, result.labels, &sums, &counts);
    relocate_empty_clusters(points, centroids, result.labels, sums, counts);
    RowMatrixD updated = centroids;
    for (int c = 0; c < k; ++c)
      if (counts[c] > 0) updated.row(c) = sums.row(c) / static_cast<double>(counts[c]);
    const double shift = (updated - centroids).squaredNorm();
    centroids = std::move(updated);
    result.iterations = iteration + 1;
    if (result.labels == previous_labels) {
      result.strictly_converged = true;
      break;
    }
    if (shift <= tolerance) break;
    previous_labels = result.labels;
  }
  if (!result.strictly_converged) assign_and_accumulate(points, centroids, result.labels, nullptr, nullptr);
  result.centroids.assign(centroids.data(), centroids.data() + k * d);
  return result;
}

}  // namespace up
