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
      throw std::invalid_argument("pair " + std::to_string(pair_index) + ": " + what + "[" +
                                  std::to_string(i / columns) + "][" + std::to_string(i % columns) + "] is not finite");
}

// For each of the K centroids (K, D), the row of `points` (N, D) nearest to it (ties: the lowest
// row), in one pass over the points.
std::vector<int64_t> nearest_rows(const float* points, int64_t n, int64_t d, const std::vector<double>& centroids) {
  const int64_t k = static_cast<int64_t>(centroids.size()) / d;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> c(centroids.data(), k,
                                                                                                   d);
  std::vector<int64_t> best(k, 0);
  std::vector<double> best_distance(k, std::numeric_limits<double>::infinity());
  Eigen::RowVectorXd x(d);  // (D) the current point in double
  for (int64_t i = 0; i < n; ++i) {
    x = Eigen::Map<const Eigen::RowVectorXf>(points + i * d, d).cast<double>();
    for (int64_t r = 0; r < k; ++r) {
      const double s = (x - c.row(r)).squaredNorm();
      if (s < best_distance[r]) best_distance[r] = s, best[r] = i;
    }
  }
  return best;
}

// Rows nearest to each k-means centroid of `points` (N, D), seeded by (seed, bin, stream).
void add_centroid_representatives(const float* points, int64_t n, int64_t d, uint64_t stream,
                                  const DictionaryBuildConfig& config, std::vector<int64_t>& kept) {
  Rng rng(config.seed, stream);
  const std::vector<double> initial = kmeans_plus_plus(points, n, d, config.kmeans.n_clusters, rng);
  const KMeansResult result = lloyd_kmeans(points, n, d, initial, config.kmeans);
  for (int64_t row : nearest_rows(points, n, d, result.centroids)) kept.push_back(row);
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
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return bin_then_index_less({pairs[a].key, pairs[a].pair_index}, {pairs[b].key, pairs[b].pair_index});
  });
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

std::vector<int64_t> cluster_sorted_bins(std::span<const BinnedIndex> sorted, const BinPairReader& read,
                                         const DictionaryBuildConfig& config, int64_t* bins) {
  std::vector<int64_t> kept;
  std::vector<float> histories, futures;  // (n, 100), (n, 240) of the current bin
  const int64_t total = static_cast<int64_t>(sorted.size());
  for (int64_t begin = 0; begin < total;) {
    int64_t end = begin + 1;
    while (end < total && same_bin(sorted[end].key, sorted[begin].key)) ++end;
    const int64_t n = end - begin;
    histories.resize(n * kHistoryValues);
    futures.resize(n * kFutureValues);
    for (int64_t i = 0; i < n; ++i)
      read(begin + i, histories.data() + i * kHistoryValues, futures.data() + i * kFutureValues);
    for (int64_t row : select_bin_representatives(histories.data(), futures.data(), n, sorted[begin].key, config))
      kept.push_back(begin + row);
    ++*bins;
    begin = end;
  }
  return kept;
}

std::vector<BinnedPair> cluster_bins(std::span<const BinnedPair> pairs, const DictionaryBuildConfig& config,
                                     int64_t* bins) {
  const std::vector<int64_t> order = order_by_bin(pairs);
  std::vector<BinnedIndex> sorted(order.size());  // (N) the pairs' keys in bin order
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = {pairs[order[i]].key, pairs[order[i]].pair_index};
  const BinPairReader read = [&](int64_t position, float* history, float* future) {
    const TrajectoryPair& pair = pairs[order[position]].pair;
    std::copy(pair.history.begin(), pair.history.end(), history);
    std::copy(pair.future.begin(), pair.future.end(), future);
  };
  std::vector<BinnedPair> kept;
  for (int64_t position : cluster_sorted_bins(sorted, read, config, bins)) kept.push_back(pairs[order[position]]);
  return kept;
}

void add_input_motion(SourceMotionStatistics& statistics, std::span<const BinnedPair> pairs,
                      const MotionThresholds& thresholds) {
  for (int source = 0; source < kPairSources; ++source)
    statistics[source].dataset = pair_source_name(static_cast<PairSource>(source));
  for (const BinnedPair& p : pairs) statistics[static_cast<int>(p.pair.source)].add(p.pair, thresholds);
}

std::vector<int64_t> flatten_motion_counts(const SourceMotionStatistics& statistics) {
  std::vector<int64_t> counts;
  for (const MotionStatistics& s : statistics) {
    counts.push_back(s.pairs);
    counts.insert(counts.end(), s.history.begin(), s.history.end());
    counts.insert(counts.end(), s.future.begin(), s.future.end());
    for (const auto& row : s.transitions) counts.insert(counts.end(), row.begin(), row.end());
  }
  return counts;
}

SourceMotionStatistics unflatten_motion_counts(std::span<const int64_t> counts) {
  constexpr size_t kPerSource = 1 + 2 * kMotionTypes + kMotionTypes * kMotionTypes;
  if (counts.size() != kPerSource * kPairSources)
    throw std::invalid_argument("unflatten_motion_counts: expected " + std::to_string(kPerSource * kPairSources) +
                                " counts, got " + std::to_string(counts.size()));
  SourceMotionStatistics statistics;
  auto next = counts.begin();
  for (int source = 0; source < kPairSources; ++source) {
    MotionStatistics& s = statistics[source];
    s.dataset = pair_source_name(static_cast<PairSource>(source));
    s.pairs = *next++;
    for (int64_t& c : s.history) c = *next++;
    for (int64_t& c : s.future) c = *next++;
    for (auto& row : s.transitions)
      for (int64_t& c : row) c = *next++;
  }
  return statistics;
}

TrajectoryDictionary assemble_dictionary(std::vector<BinnedPair> kept, int64_t input_pairs, int64_t bins,
                                         const SourceMotionStatistics& input_motion,
                                         const DictionaryBuildConfig& config) {
  if (kept.empty()) throw std::invalid_argument("assemble_dictionary: no entries (were there any pairs?)");
  std::sort(kept.begin(), kept.end(), [](const BinnedPair& a, const BinnedPair& b) {
    return bin_then_index_less({a.key, a.pair_index}, {b.key, b.pair_index});
  });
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
    dictionary.entry_motion.add(entry.pair, config.motion);
  }
  dictionary.entry_motion.dataset = "dictionary";
  dictionary.input_motion = input_motion;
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
  SourceMotionStatistics input_motion;
  add_input_motion(input_motion, binned, config.motion);
  int64_t bins = 0;
  std::vector<BinnedPair> kept = cluster_bins(binned, config, &bins);
  return assemble_dictionary(std::move(kept), static_cast<int64_t>(pairs.size()), bins, input_motion, config);
}

}  // namespace up
