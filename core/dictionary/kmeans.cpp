#include "core/dictionary/kmeans.h"

#include "core/dictionary/ordered_sums.h"
#include "core/tensor/tensor.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace up {
namespace {

using RowMatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double uniform_double(Rng& rng) { return static_cast<double>(rng.next_u64() >> 11) * (1.0 / 9007199254740992.0); }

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

// Bound on the float32 rounding of a score x·c − ½||c||² (Eigen's 16-wide packet dot products of
// D <= 240 terms err by far less), relative to |x|·|c| + |c|².
constexpr double kScoreRoundoff = 4e-6;

// Per-dimension mean (D) of the points, in double.
Eigen::RowVectorXd column_mean(ConstMatrixMap points) {
  Eigen::RowVectorXd sums(points.cols());
  ordered_column_sums(points.data(), points.rows(), points.cols(), sums.data());
  return sums / static_cast<double>(points.rows());
}

// Mean over dimensions of the per-dimension variance of the points (scikit-learn's _tolerance).
double mean_variance(ConstMatrixMap points, const Eigen::RowVectorXd& mean) {
  std::vector<double> row_sums(points.rows());  // (N) ||x_i − mean||²
  ordered_squared_distances(points.data(), points.rows(), points.cols(), mean.data(), row_sums.data());
  double sum = 0;
  for (double s : row_sums) sum += s;
  return sum / static_cast<double>(points.rows() * points.cols());
}

// The float32 centroids the scores use, and how far they moved since the previous ones.
struct ScoringCentroids {
  RowMatrix values;                         // (K, D) float32 copies of the centroids
  Eigen::RowVectorXf half_norms;            // (K) ½||c||²
  double largest_norm = 0;                  // max ||c||
  std::vector<double> moved;                // (K) ||c − c_previous||, 0 on the first iteration
  double moved_most = 0, moved_second = 0;  // the two largest of `moved`

  void update(const RowMatrixD& centroids) {
    RowMatrix next = centroids.cast<float>();
    const int64_t k = next.rows();
    moved.assign(k, 0.0);
    if (values.rows() == k)
      for (int64_t c = 0; c < k; ++c) moved[c] = (next.row(c) - values.row(c)).cast<double>().norm();
    std::vector<double> sorted = moved;
    std::sort(sorted.begin(), sorted.end(), std::greater<>());
    moved_most = sorted[0], moved_second = k > 1 ? sorted[1] : 0.0;
    values = std::move(next);
    half_norms = 0.5f * values.rowwise().squaredNorm().transpose();
    largest_norm = std::sqrt(static_cast<double>(values.rowwise().squaredNorm().maxCoeff()));
  }
  // How far any centroid other than `c` moved at most.
  double moved_other_than(int32_t c) const { return moved[c] == moved_most ? moved_second : moved_most; }
};

// Labels with Hamerly's bounds (2010): upper[i] >= the exact distance of point i to its
// centroid, lower[i] <= its exact distance to every other centroid. When the bounds show a gap
// wider than the float32 rounding of both scores, the float32 rule (the largest x·c − ½||c||²,
// ties to the lower cluster) must pick the same centroid, so the point is skipped; the labels
// are therefore those of scoring every point each iteration, at a fraction of the passes.
class BoundedAssignment {
 public:
  explicit BoundedAssignment(ConstMatrixMap points) : points_(points), norms_(points.rows()) {
    ordered_squared_norms(points.data(), points.rows(), points.cols(), norms_.data());
    for (double& norm : norms_) norm = std::sqrt(norm);
    labels_.assign(points.rows(), -1);
    upper_.assign(points.rows(), std::numeric_limits<double>::infinity());
    lower_.assign(points.rows(), 0.0);
  }

  // Moves the bounds by the centroids' shift, then relabels every point the bounds cannot vouch
  // for; calls moved(i, from, to) for each label that changed (from = −1 on the first call).
  template <typename Moved>
  int64_t assign(const ScoringCentroids& centroids, Moved moved) {
    int64_t changed = 0;
    for (int64_t i = 0; i < points_.rows(); ++i) {
      const int32_t label = labels_[i];
      if (label >= 0) {
        upper_[i] += centroids.moved[label];
        lower_[i] = std::max(0.0, lower_[i] - centroids.moved_other_than(label));
        if (lower_[i] > 0 && lower_[i] * lower_[i] - upper_[i] * upper_[i] > 4 * roundoff(i, centroids)) continue;
      }
      const int32_t now = score(i, centroids);
      if (now != label) {
        moved(i, label, now);
        labels_[i] = now;
        ++changed;
      }
    }
    return changed;
  }
  const std::vector<int32_t>& labels() const { return labels_; }

 private:
  double roundoff(int64_t i, const ScoringCentroids& c) const {
    return kScoreRoundoff * (norms_[i] * c.largest_norm + c.largest_norm * c.largest_norm);
  }
  // The float32 rule for point i; resets its bounds from the scores (widened by their rounding).
  int32_t score(int64_t i, const ScoringCentroids& c) {
    const auto x = points_.row(i);
    int32_t best = 0;
    float best_score = x.dot(c.values.row(0)) - c.half_norms(0);
    float second_score = -std::numeric_limits<float>::infinity();
    for (int64_t k = 1; k < c.values.rows(); ++k) {
      const float s = x.dot(c.values.row(k)) - c.half_norms(k);
      if (s > best_score) second_score = best_score, best_score = s, best = static_cast<int32_t>(k);
      else second_score = std::max(second_score, s);
    }
    const double squared_norm = norms_[i] * norms_[i], slack = 2 * roundoff(i, c);  // d² = |x|² − 2s
    upper_[i] = std::sqrt(std::max(0.0, squared_norm - 2.0 * best_score + slack));
    lower_[i] = std::isinf(second_score) ? std::numeric_limits<double>::infinity()
                                         : std::sqrt(std::max(0.0, squared_norm - 2.0 * second_score - slack));
    return best;
  }

  ConstMatrixMap points_;
  std::vector<double> norms_;  // (N) |x_i|
  std::vector<int32_t> labels_;
  std::vector<double> upper_, lower_;  // (N) each
};

// Per-cluster sums (K, D) and counts (K) of the points under `labels`, from scratch.
void accumulate(ConstMatrixMap points, const std::vector<int32_t>& labels, RowMatrixD& sums,
                std::vector<int64_t>& counts) {
  sums.setZero();
  std::fill(counts.begin(), counts.end(), 0);
  for (int64_t i = 0; i < points.rows(); ++i) {
    sums.row(labels[i]) += points.row(i).cast<double>();
    ++counts[labels[i]];
  }
}

// scikit-learn's _relocate_empty_clusters_dense: each empty cluster takes the point farthest from
// the centroid it was assigned to (before this iteration's update).
// Returns whether any cluster was empty.
bool relocate_empty_clusters(ConstMatrixMap points, const RowMatrixD& old_centroids, const std::vector<int32_t>& labels,
                             RowMatrixD& sums, std::vector<int64_t>& counts) {
  std::vector<int64_t> empty;
  for (int64_t c = 0; c < static_cast<int64_t>(counts.size()); ++c)
    if (counts[c] == 0) empty.push_back(c);
  if (empty.empty()) return false;
  const int64_t n = points.rows(), d = points.cols();
  std::vector<double> distance(n);
  for (int64_t i = 0; i < n; ++i)
    ordered_squared_distances(points.data() + i * d, 1, d, old_centroids.data() + labels[i] * d, &distance[i]);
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
  return true;
}

}  // namespace

std::vector<double> kmeans_plus_plus(const float* points, int64_t n, int64_t d, int k, Rng& rng) {
  check_sizes(n, d, k, "kmeans_plus_plus");
  std::vector<double> centroids(static_cast<size_t>(k * d));
  auto set_centroid = [&](int c, int64_t point) {
    for (int64_t j = 0; j < d; ++j) centroids[c * d + j] = points[point * d + j];
  };
  set_centroid(0, static_cast<int64_t>(rng.below(static_cast<uint64_t>(n))));
  std::vector<double> closest(n), cumulative(n);  // (N) each
  ordered_squared_distances(points, n, d, centroids.data(), closest.data());
  const int trials = 2 + static_cast<int>(std::log(static_cast<double>(k)));
  RowMatrixD candidates(trials, d);                    // (T, D) the candidate centres of one step
  std::vector<double> candidate_distance(trials * n);  // (T, N) min(closest, distance to candidate)
  std::vector<double> candidate_potential(trials);
  std::vector<int64_t> candidate_point(trials);
  for (int c = 1; c < k; ++c) {
    std::partial_sum(closest.begin(), closest.end(), cumulative.begin());
    const double potential = cumulative.back();
    for (int t = 0; t < trials; ++t) {  // all candidates are drawn first, as scikit-learn does
      candidate_point[t] = sample_by_potential(cumulative, uniform_double(rng) * potential);
      candidates.row(t) = Eigen::Map<const Eigen::RowVectorXf>(points + candidate_point[t] * d, d).cast<double>();
    }
    std::fill(candidate_potential.begin(), candidate_potential.end(), 0.0);
    ordered_squared_distances_to_each(points, n, d, candidates.data(), trials, candidate_distance.data());
    for (int t = 0; t < trials; ++t) {
      double* distance = candidate_distance.data() + t * n;
      for (int64_t i = 0; i < n; ++i) {
        distance[i] = std::min(closest[i], distance[i]);
        candidate_potential[t] += distance[i];
      }
    }
    const int best = static_cast<int>(std::min_element(candidate_potential.begin(), candidate_potential.end()) -
                                      candidate_potential.begin());  // ties: the earlier candidate
    set_centroid(c, candidate_point[best]);
    std::copy_n(candidate_distance.begin() + best * n, n, closest.begin());
  }
  return centroids;
}

KMeansResult lloyd_kmeans(const float* points_data, int64_t n, int64_t d, const std::vector<double>& initial_centroids,
                          const KMeansConfig& config) {
  const int k = config.n_clusters;
  check_sizes(n, d, k, "lloyd_kmeans");
  if (static_cast<int64_t>(initial_centroids.size()) != k * d)
    throw std::invalid_argument("lloyd_kmeans: initial centroids must be (K, D)");
  const ConstMatrixMap raw(points_data, n, d);
  const Eigen::RowVectorXd mean = column_mean(raw);
  const double tolerance = config.tolerance * mean_variance(raw, mean);
  // Centred as scikit-learn does (X −= X.mean() in float32): smaller scores, smaller rounding.
  const Eigen::RowVectorXf mean_f = mean.cast<float>();
  const RowMatrix centred = raw.rowwise() - mean_f;  // (N, D)
  const ConstMatrixMap points(centred.data(), n, d);
  const Eigen::RowVectorXd offset = mean_f.cast<double>();

  KMeansResult result;
  RowMatrixD centroids = Eigen::Map<const RowMatrixD>(initial_centroids.data(), k, d);  // (K, D)
  centroids.rowwise() -= offset;
  RowMatrixD sums = RowMatrixD::Zero(k, d);  // (K, D) per-cluster sums of the current labels
  std::vector<int64_t> counts(k, 0);
  ScoringCentroids scoring;
  BoundedAssignment assignment(points);
  bool sums_stale = false;  // after a relocation the sums no longer follow the labels
  auto move_point = [&](int64_t i, int32_t from, int32_t to) {
    if (sums_stale) return;
    if (from >= 0) sums.row(from) -= points.row(i).cast<double>(), --counts[from];
    sums.row(to) += points.row(i).cast<double>(), ++counts[to];
  };
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    scoring.update(centroids);
    const int64_t changed = assignment.assign(scoring, move_point);
    if (sums_stale) accumulate(points, assignment.labels(), sums, counts), sums_stale = false;
    sums_stale = relocate_empty_clusters(points, centroids, assignment.labels(), sums, counts);
    RowMatrixD updated = centroids;
    for (int c = 0; c < k; ++c)
      if (counts[c] > 0) updated.row(c) = sums.row(c) / static_cast<double>(counts[c]);
    const double shift = (updated - centroids).squaredNorm();
    centroids = std::move(updated);
    result.iterations = iteration + 1;
    if (iteration > 0 && changed == 0) {
      result.strictly_converged = true;
      break;
    }
    if (shift <= tolerance) break;
  }
  if (!result.strictly_converged) {
    scoring.update(centroids);
    assignment.assign(scoring, [](int64_t, int32_t, int32_t) {});
  }
  result.labels = assignment.labels();
  centroids.rowwise() += offset;
  result.centroids.assign(centroids.data(), centroids.data() + k * d);
  return result;
}

}  // namespace up
