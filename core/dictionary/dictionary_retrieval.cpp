#include "core/dictionary/dictionary_retrieval.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

namespace up {
namespace {

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;  // 100
constexpr int kFutureValues = kFutureSteps * kFutureFeatures;     // 240
constexpr int64_t kQueryBlock = 256;  // queries per matrix product (amortises GEMM packing)
constexpr int kRescoredExtra = 16;  // candidates beyond K that are re-scored exactly

// Standardised features scaled to unit length; a zero vector stays zero (its cosine is 0).
Eigen::RowVectorXf unit_standardised(const MotionFeatures& f, const MotionFeatures& mean, const MotionFeatures& std_dev) {
  Eigen::RowVectorXf z(kMotionFeatures);
  for (int j = 0; j < kMotionFeatures; ++j) z(j) = (f[j] - mean[j]) / std_dev[j];
  const float norm = z.norm();
  return norm > 0 ? Eigen::RowVectorXf(z / norm) : Eigen::RowVectorXf(z.setZero());
}

// Keeps the best K (score, entry) of a row scanned in entry order; a later entry must score
// strictly higher to displace, which breaks ties towards the lower entry.
struct TopK {
  explicit TopK(int k) : scores(k, -std::numeric_limits<float>::infinity()), entries(k, -1) {}
  void offer(float score, int32_t entry) {
    int slot = static_cast<int>(scores.size()) - 1;
    if (!(score > scores[slot])) return;
    while (slot > 0 && score > scores[slot - 1]) {
      scores[slot] = scores[slot - 1], entries[slot] = entries[slot - 1];
      --slot;
    }
    scores[slot] = score, entries[slot] = entry;
  }
  std::vector<float> scores;
  std::vector<int32_t> entries;
};

// The best `pool` entries of a score row (M), ties to the lower entry, returned in entry order.
// Two passes: the pool-th largest of the per-block maxima is a lower bound t on the pool-th
// largest score (those block maxima are pool distinct scores >= t), so only scores >= t can be
// among the best; they are few, and a partial sort picks the best among them.
std::vector<int32_t> best_entries(const float* scores, int64_t m, int pool, std::vector<float>& block_maxima,
                                  std::vector<float>& scratch, std::vector<int32_t>& survivors) {
  constexpr int64_t kBlock = 32;
  block_maxima.clear();
  for (int64_t begin = 0; begin < m; begin += kBlock)
    block_maxima.push_back(ConstVectorMap(scores + begin, std::min(kBlock, m - begin)).maxCoeff());
  float threshold = -std::numeric_limits<float>::infinity();
  if (static_cast<int64_t>(block_maxima.size()) >= pool) {
    scratch = block_maxima;
    std::nth_element(scratch.begin(), scratch.begin() + (pool - 1), scratch.end(), std::greater<>());
    threshold = scratch[pool - 1];
  }
  survivors.clear();
  for (size_t block = 0; block < block_maxima.size(); ++block) {
    if (block_maxima[block] < threshold) continue;  // nothing in this block can be among the best
    for (int64_t i = block * kBlock; i < std::min<int64_t>(m, (block + 1) * kBlock); ++i)
      if (scores[i] >= threshold) survivors.push_back(static_cast<int32_t>(i));
  }
  auto better = [&](int32_t a, int32_t b) { return scores[a] != scores[b] ? scores[a] > scores[b] : a < b; };
  const int keep = std::min<int>(pool, static_cast<int>(survivors.size()));
  std::partial_sort(survivors.begin(), survivors.begin() + keep, survivors.end(), better);
  std::vector<int32_t> best(survivors.begin(), survivors.begin() + keep);
  std::sort(best.begin(), best.end());
  return best;
}

}  // namespace

DictionaryRetriever::DictionaryRetriever(const TrajectoryDictionary& dictionary)
    : entries_(dictionary.size()),
      feature_config_(dictionary.config.features),
      feature_mean_(dictionary.feature_mean),
      feature_std_(dictionary.feature_std),
      unit_features_(entries_, kMotionFeatures),
      futures_(dictionary.futures) {
  if (entries_ == 0) throw std::invalid_argument("DictionaryRetriever: the dictionary is empty");
  const ConstMatrixMap histories(dictionary.histories.data(), entries_, kHistoryValues);
  mean_history_ = histories.colwise().mean();
  histories_ = histories.rowwise() - mean_history_;
  for (int64_t i = 0; i < entries_; ++i) {
    MotionFeatures f;
    std::copy_n(dictionary.features.data() + i * kMotionFeatures, kMotionFeatures, f.begin());
    unit_features_.row(i) = unit_standardised(f, feature_mean_, feature_std_);
  }
  history_norms_ = histories_.rowwise().squaredNorm().transpose();
}

RetrievalResult DictionaryRetriever::retrieve(const Tensor& query_histories, const RetrievalConfig& config) const {
  RetrievalResult result;
  retrieve_into(query_histories, config, &result);
  return result;
}

void DictionaryRetriever::retrieve_into(const Tensor& query_histories, const RetrievalConfig& config,
                                        RetrievalResult* result_ptr) const {
  check_shape(query_histories, {-1, kHistorySteps, kHistoryFeatures}, "DictionaryRetriever::retrieve", "query_histories");
  if (config.top_k < 1 || config.top_k > entries_)
    throw std::invalid_argument("DictionaryRetriever::retrieve: top_k must be in [1, " + std::to_string(entries_) +
                                "], got " + std::to_string(config.top_k));
  if (!(config.alpha >= 0 && config.alpha <= 1))
    throw std::invalid_argument("DictionaryRetriever::retrieve: alpha must be in [0, 1]");
  const int64_t batch = query_histories.dim(0), k = config.top_k;
  for (int64_t i = 0; i < query_histories.numel(); ++i)
    if (!std::isfinite(query_histories[i]))
      throw std::invalid_argument("DictionaryRetriever::retrieve: query " + std::to_string(i / kHistoryValues) +
                                  " holds a value that is not finite");
  const ConstMatrixMap queries(query_histories.data(), batch, kHistoryValues);  // (B, 100)
  RetrievalResult& result = *result_ptr;
  result.indices.resize(batch * k);
  if (result.scores.shape() != Shape{batch, k}) result.scores = Tensor({batch, k});
  if (result.futures.shape() != Shape{batch, k, kFutureSteps, kFutureFeatures})
    result.futures = Tensor({batch, k, kFutureSteps, kFutureFeatures});

  RowMatrix query_units(kQueryBlock, kMotionFeatures);  // (b, 5)
  RowMatrix centred(kQueryBlock, kHistoryValues);        // (b, 100) queries minus the mean history
  RowMatrix cosines(kQueryBlock, entries_);              // (b, M)
  RowMatrix distances(kQueryBlock, entries_);            // (b, M) ||h_q − h_i|| (expansion)
  const float similarity_weight = 0.5f * config.alpha, distance_weight = 1.0f - config.alpha;
  const int pool = static_cast<int>(std::min<int64_t>(entries_, k + kRescoredExtra));
  std::vector<float> block_maxima, scratch;
  std::vector<int32_t> survivors;
  for (int64_t begin = 0; begin < batch; begin += kQueryBlock) {
    const int64_t rows = std::min(kQueryBlock, batch - begin);
    for (int64_t r = 0; r < rows; ++r)
      query_units.row(r) = unit_standardised(
          compute_motion_features(query_histories.data() + (begin + r) * kHistoryValues, feature_config_), feature_mean_,
          feature_std_);
    centred.topRows(rows) = queries.middleRows(begin, rows).rowwise() - mean_history_;
    cosines.topRows(rows).noalias() = query_units.topRows(rows) * unit_features_.transpose();
    distances.topRows(rows).noalias() = -2.0f * centred.topRows(rows) * histories_.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      auto row = distances.row(r);  // (M) distances, then scores
      row = ((row + history_norms_).array() + centred.row(r).squaredNorm()).max(0.0f).sqrt().matrix();
      const float largest = row.maxCoeff();
      const float distance_scale = largest > 0 ? distance_weight / largest : 0.0f;
      row = (similarity_weight * (cosines.row(r).array() + 1.0f) - distance_scale * row.array()).matrix();
      TopK top(static_cast<int>(k));  // the best `pool` re-scored with directly computed distances
      for (int32_t i : best_entries(row.data(), entries_, pool, block_maxima, scratch, survivors))
        top.offer(similarity_weight * (1.0f + cosines(r, i)) - distance_scale * (centred.row(r) - histories_.row(i)).norm(), i);
      const int64_t q = begin + r;
      for (int64_t j = 0; j < k; ++j) {
        result.indices[q * k + j] = top.entries[j];
        result.scores[q * k + j] = top.scores[j];
        std::copy_n(futures_.data() + top.entries[j] * kFutureValues, kFutureValues,
                    result.futures.data() + (q * k + j) * kFutureValues);
      }
    }
  }
}

Tensor DictionaryRetriever::candidate_futures(const Tensor& query_histories, const RetrievalConfig& config) const {
  return retrieve(query_histories, config).futures;
}

}  // namespace up
