// History-based retrieval from the trajectory dictionary (paper eq. for S; uniplanner.md §7).
//
// For query history h_q and entry i:
//   S_i = α · (1 + cos(z_q, z_i)) / 2 − (1 − α) · ||h_q − h_i|| / max_j ||h_q − h_j||
// where z = (F − mean) / std are the motion features standardised by the dictionary's statistics
// (cos = 0 when either z is zero) and h are the flattened (100) histories; the distance term is 0
// when every distance is 0. The top K entries by S (ties: lower entry index) are returned, best
// first, with their futures: the (B, K, 80, 3) tensor of candidate futures that HFTDN consumes.
//
// Exact top K at a fraction of a full distance GEMM: the centred entry histories are split into
// their projection y on the top 16 principal directions P (16, 100) of the dictionary and a
// residual r of norm ρ, so that ||h_q − h_i||² = ||y_q − y_i||² + ||r_q − r_i||² lies between
// ||y_q − y_i||² + (ρ_q − ρ_i)² and ||y_q − y_i||² + (ρ_q + ρ_i)² (plus a float rounding
// slack). One (b, 16)·(16, M) GEMM gives these bounds for a block of queries; the cosines come
// from the (5, M) standardised features. Per query:
//   1. the largest distance: only entries whose upper bound reaches the largest lower bound can
//      be the farthest; their distances are computed directly and the largest is the normaliser;
//   2. the score's lower bounds give τ, the K-th best lower bound (partial selection); every
//      entry whose upper bound reaches τ is scored with its directly computed distance;
//   3. the top K of those (ties: lower entry index) are the result.
// The pruning drops only entries that provably cannot be in the top K, so the result is the one
// of scoring every entry with direct distances (tests/unit/dictionary_retrieval_test.cpp).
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

// Buffers of one query block, kept between calls so that a batch allocates nothing. Per-entry
// rows are padded to P = M rounded up to a multiple of 32 (one scan block).
struct RetrievalWorkspace {
  RowMatrix centred, projected, cross;  // (b, 100), (b, 16), (b, P)
  RowMatrix rows;                       // (5, P) per query: distance bounds, similarity, score bounds
  std::vector<float> lower_maxima, upper_maxima, low_maxima, high_maxima;  // (P / 32) block maxima
  std::vector<float> scratch;
  std::vector<int32_t> survivors;
};

struct RetrievalResult {
  std::vector<int32_t> indices;  // (B, K) dictionary entry of each candidate, best first
  Tensor scores;                 // (B, K)
  Tensor futures;                // (B, K, 80, 3) the candidates' futures
  RetrievalWorkspace workspace;  // reused by retrieve_into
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
  // The top K of one query (row r of the block) into result row q.
  void retrieve_one(int64_t r, int64_t q, const float* query_units, const RetrievalConfig& config,
                    RetrievalResult& result) const;
  float direct_distance(const float* centred_query, int64_t entry) const;

  int64_t entries_ = 0;                // M
  int64_t padded_ = 0;                 // P: M rounded up to a multiple of the scan block
  MotionFeatureConfig feature_config_;
  MotionFeatures feature_mean_{}, feature_std_{};
  RowMatrix unit_features_;            // (5, P) standardised features scaled to unit length (or zero), by column
  Eigen::RowVectorXf mean_history_;    // (100) mean over the entries
  RowMatrix histories_;                // (M, 100) centred by mean_history_
  RowMatrix basis_;                    // (16, 100) top principal directions of histories_, orthonormal rows
  RowMatrix projected_;                // (P, 16) y_i = P h_i (zero rows past M)
  Eigen::RowVectorXf projected_norms_;  // (P) ||y_i||²
  Eigen::RowVectorXf residual_norms_;   // (P) ρ_i = ||h_i − Pᵀ y_i||
  Tensor futures_;                     // (M, 80, 3)
};

}  // namespace up
