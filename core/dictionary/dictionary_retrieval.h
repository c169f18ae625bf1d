// History-based retrieval from the trajectory dictionary (paper eq. for S; uniplanner.md §7).
//
// For query history h_q and entry i:
//   S_i = α · (1 + cos(z_q, z_i)) / 2 − (1 − α) · ||h_q − h_i|| / max_j ||h_q − h_j||
// where z = (F − mean) / std are the motion features standardised by the dictionary's statistics
// (cos = 0 when either z is zero) and h are the flattened (100) histories; the distance term is 0
// when every distance is 0. The top K entries by S (ties: lower entry index) are returned, best
// first, with their futures: the (B, K, 80, 3) tensor of candidate futures that HFTDN consumes.
//
// Scores are computed for a block of queries at once with two matrix products,
// (b, 5)·(5, M) for the cosines and (b, 100)·(100, M) for ||h_q||² + ||h_i||² − 2 h_q·h_i, on
// histories centred by the dictionary's mean history (distances are unchanged; the expansion's
// float32 cancellation is much smaller on centred vectors). The best candidates of that pass
// are then re-scored with their distances computed directly, so the reported scores and the
// order of the top K do not carry the expansion's rounding.
#pragma once

#include "core/dictionary/trajectory_dictionary.h"
#include "core/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

struct RetrievalConfig {
  int top_k = 9;
  float alpha = 0.3f;
};

struct RetrievalResult {
  std::vector<int32_t> indices;  // (B, K) dictionary entry of each candidate, best first
  Tensor scores;                 // (B, K)
  Tensor futures;                // (B, K, 80, 3) the candidates' futures
};

class DictionaryRetriever {
 public:
  explicit DictionaryRetriever(const TrajectoryDictionary& dictionary);

  // query_histories (B, 20, 5). Throws when K is not in [1, M] or α not in [0, 1].
  RetrievalResult retrieve(const Tensor& query_histories, const RetrievalConfig& config) const;
  // The same into *result, reusing its buffers when their shapes already fit (no allocation).
  void retrieve_into(const Tensor& query_histories, const RetrievalConfig& config, RetrievalResult* result) const;
  // Just the (B, K, 80, 3) candidate futures.
  Tensor candidate_futures(const Tensor& query_histories, const RetrievalConfig& config) const;

  int64_t size() const { return entries_; }

 private:
  int64_t entries_ = 0;               // M
  MotionFeatureConfig feature_config_;
  MotionFeatures feature_mean_{}, feature_std_{};
  RowMatrix unit_features_;           // (M, 5) standardised features scaled to unit length (or zero)
  Eigen::RowVectorXf mean_history_;   // (100) mean over the entries
  RowMatrix histories_;               // (M, 100) centred by mean_history_
  Eigen::RowVectorXf history_norms_;  // (M) ||h_i||² of the centred histories
  Tensor futures_;                    // (M, 80, 3)
};

}  // namespace up
