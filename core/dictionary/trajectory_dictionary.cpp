#include "core/dictionary/trajectory_dictionary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace up {
namespace {

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;  // 100
constexpr int kFutureValues = kFutureSteps * kFutureFeatures;     // 240
constexpr uint64_t kHistoryStream = 1, kFutureStream = 2;

void check_finite(const float* values, int count, int columns, int64_t pair_index, const char* what) {
  for (int i = 0; i < count; ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument("pair " + std::to_string(pair_index) + ": " + what + "[" + std::to_string(i / columns) +
                                  "][" + std::to_string(i % columns) + "] is not finite");
}

bool bin_then_index_less(const BinnedPair& a, const BinnedPair& b) {
  return a.key != b.key ? a.key < b.key : a.pair_index < b.pair_index;
}

// Row of `points` (N, D) nearest to `centroid` (D); ties go to the lowest row.
int64_t nearest_row(const float* points, int64_t n, int64_t d, const double* centroid) {
  int64_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int64_t i = 0; i < n; ++i) {
    double s = 0;
    for (int64_t j = 0; j < d; ++j) {
      const double diff = points[i * d + j] - centroid[j];
      s += diff * diff;
    }
    if (s < best_distance) best_distance = s, best = i;
  }
  return best;
}

// Rows nearest to each k-means centroid of `points` (N, D), seeded by (seed, bin, stream).
void add_centroid_representatives(const float* points, int64_t n, int64_t d, uint64_t stream,
                                  const DictionaryBuildConfig& config, std::vector<int64_t>& kept) {
  Rng rng(config.seed, stream);
  const std::vector<double> initial = kmeans_plus_plus(points, n, d, config.kmeans.n_clusters, rng);
  const KMeansResult result = lloyd_kmeans(points, n, d, initial, config.kmeans);
  for (int c = 0; c < config.kmeans.n_clusters; ++c) kept.push_back(nearest_row(points, n, d, &result.centroids[c * d]));
}

MotionFeatures population_mean(const Tensor& features) {
  MotionFeatures mean{};
  const int64_t m = features.dim(0);
  for (int f = 0; f < kMotionFeatures; ++f) {
    double s = 0;
    for (int64_t i = 0; i < m; ++i) s += features[i * kMotionFeatures + f];
    mean[f] = static_cast<float>(s / static_cast<double>(m));
  }
  return mean;
}

MotionFeatures population_std(const Tensor& features, const MotionFeatures& mean) {
  MotionFeatures std_dev{};
  const int64_t m = features.dim(0);
  for (int f = 0; f < kMotionFeatures; ++f) {
    double s = 0;
    for (int64_t i = 0; i < m; ++i) {
      const double diff = static_cast<double>(features[i * kMotionFeatures + f]) - mean[f];
      s += diff * diff;
    }
    const double value = std::sqrt(s / static_cast<double>(m));
    std_dev[f] = value < 1e-6 ? 1.0f : static_cast<float>(value);
  }
  return std_dev;
}

}  // namespace

void bin_pair(BinnedPair& binned, const DictionaryBuildConfig& config) {
  check_finite(binned.pair.history.data(), kHistoryValues, kHistoryFeatures, binned.pair_index, "history");
  check_finite(binned.pair.future.data(), kFutureValues, kFutureFeatures, binned.pair_index, "future");
  binned.features = compute_motion_features(binned.pair.history.data(), config.features);
  binned.key = compute_bin_key(binned.features, config.resolution);
}

std::vector<int64_t> order_by_bin(std::span<const BinnedPair> pairs) {
  std::vector<int64_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return bin_then_index_less(pairs[a], pairs[b]); });
  return order;
}

std::vector<int64_t> select_bin_representatives(const float* histories, const float* futures, int64_t n,
                                                const BinKey& key, const DictionaryBuildConfig& config) {
  std::vector<int64_t> kept;
  if (n < config.kmeans.n_clusters) {
    kept.resize(n);
    std::iota(kept.begin(), kept.end(), 0);
    return kept;
  }
  const uint64_t bin = bin_key_hash(key);
  add_centroid_representatives(histories, n, kHistoryValues, bin ^ kHistoryStream, config, kept);
  add_centroid_representatives(futures, n, kFutureValues, bin ^ kFutureStream, config, kept);
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  return kept;
}

std::vector<BinnedPair> cluster_bins(std::span<const BinnedPair> pairs, const DictionaryBuildConfig& config,
                                     int64_t* bins) {
  const std::vector<int64_t> order = order_by_bin(pairs);
  std::vector<BinnedPair> kept;
  std::vector<float> histories, futures;  // (n, 100), (n, 240) of the current bin
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin + 1;
    while (end < order.size() && pairs[order[end]].key == pairs[order[begin]].key) ++end;
    const int64_t n = static_cast<int64_t>(end - begin);
    histories.resize(n * kHistoryValues);
    futures.resize(n * kFutureValues);
    for (int64_t i = 0; i < n; ++i) {
      const TrajectoryPair& pair = pairs[order[begin + i]].pair;
      std::copy(pair.history.begin(), pair.history.end(), histories.begin() + i * kHistoryValues);
      std::copy(pair.future.begin(), pair.future.end(), futures.begin() + i * kFutureValues);
    }
    for (int64_t row : select_bin_representatives(histories.data(), futures.data(), n, pairs[order[begin]].key, config))
      kept.push_back(pairs[order[begin + row]]);
    ++*bins;
    begin = end;
  }
  return kept;
}

TrajectoryDictionary assemble_dictionary(std::vector<BinnedPair> kept, int64_t input_pairs, int64_t bins,
                                         const DictionaryBuildConfig& config) {
  if (kept.empty()) throw std::invalid_argument("assemble_dictionary: no entries (were there any pairs?)");
  std::sort(kept.begin(), kept.end(), bin_then_index_less);
  const int64_t m = static_cast<int64_t>(kept.size());
  TrajectoryDictionary dictionary;
  dictionary.config = config;
  dictionary.histories = Tensor({m, kHistorySteps, kHistoryFeatures});
  dictionary.futures = Tensor({m, kFutureSteps, kFutureFeatures});
  dictionary.features = Tensor({m, kMotionFeatures});
  for (int64_t i = 0; i < m; ++i) {
    const BinnedPair& entry = kept[i];
    std::copy(entry.pair.history.begin(), entry.pair.history.end(), dictionary.histories.data() + i * kHistoryValues);
    std::copy(entry.pair.future.begin(), entry.pair.future.end(), dictionary.futures.data() + i * kFutureValues);
    std::copy(entry.features.begin(), entry.features.end(), dictionary.features.data() + i * kMotionFeatures);
    dictionary.bin_keys.push_back(entry.key);
    dictionary.pair_indices.push_back(entry.pair_index);
    dictionary.sources.push_back(entry.pair.source);
  }
  dictionary.feature_mean = population_mean(dictionary.features);
  dictionary.feature_std = population_std(dictionary.features, dictionary.feature_mean);
  dictionary.input_pairs = input_pairs;
  dictionary.bins = bins;
  return dictionary;
}

TrajectoryDictionary build_trajectory_dictionary(std::span<const TrajectoryPair> pairs,
                                                 const DictionaryBuildConfig& config) {
  if (pairs.empty()) throw std::invalid_argument("build_trajectory_dictionary: no pairs");
  std::vector<BinnedPair> binned(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    binned[i].pair = pairs[i];
    binned[i].pair_index = static_cast<int64_t>(i);
    bin_pair(binned[i], config);
  }
  int64_t bins = 0;
  std::vector<BinnedPair> kept = cluster_bins(binned, config, &bins);
  return assemble_dictionary(std::move(kept), static_cast<int64_t>(pairs.size()), bins, config);
}

}  // namespace up
