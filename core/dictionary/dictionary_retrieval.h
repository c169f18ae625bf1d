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
// Entries are taken in groups of 32 consecutive entries (G = P / 32 groups).
struct RetrievalWorkspace {
  RowMatrix centred, projected;  // (b, 100), (b, 16)
  RowMatrix group_cross;         // (b, G) y_q · c_g
  RowMatrix rows;                // (5, P) per query: distance bounds, similarity, score bounds (bounded groups only)
  RowMatrix group_bounds;        // (6, G) per query: distance bounds, score bounds of each group, two temporaries
  std::vector<uint8_t> bounded;  // (G) whether the group's per-entry distance bounds are in `rows`
  std::vector<float> scratch, selection;  // group maxima; values of a partial selection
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
  // What the per-entry bounds need of one query.
  struct QueryTerms {
    const float* projected = nullptr;  // (16) y_q
    float projected_norm = 0;          // ||y_q||²
    float residual = 0;                // ρ_q
    float slack = 0;                   // rounding slack of the query's squared norms
  };
  void bound_block_distances(int64_t block, const QueryTerms& query, RetrievalWorkspace& w) const;
  void summarise_groups(const RowMatrix& projected);  // (M, 16) the entries' y_i
  float kth_largest_score(const float* score_low, float tau0, int k, RetrievalWorkspace& w) const;

  int64_t entries_ = 0;                // M
  int64_t padded_ = 0;                 // P: M rounded up to a multiple of the scan block
  MotionFeatureConfig feature_config_;
  MotionFeatures feature_mean_{}, feature_std_{};
  RowMatrix unit_features_;            // (5, P) standardised features scaled to unit length (or zero), by column
  Eigen::RowVectorXf mean_history_;    // (100) mean over the entries
  std::vector<int32_t> entry_of_;      // (M) dictionary entry of each row below (spatial order)
  RowMatrix histories_;                // (M, 100) centred by mean_history_
  RowMatrix basis_;                    // (16, 100) top principal directions of histories_, orthonormal rows
  RowMatrix projected_by_direction_;   // (16, P) y_i = P h_i by column (zero columns past M)
  Eigen::RowVectorXf projected_norms_;  // (P) ||y_i||²
  Eigen::RowVectorXf residual_norms_;   // (P) ρ_i = ||h_i − Pᵀ y_i||
  // Groups of 32 consecutive entries: centre c_g of their y_i, and per group (rows of
  // group_rows_) the ball radius max ||y_i − c_g||, min and max ρ_i, max ||y_i||² + ρ_i², ||c_g||²
  // and the entry count; the box of their unit features.
  RowMatrix group_centres_;             // (G, 16)
  RowMatrix group_rows_;                // (6, G)
  RowMatrix group_feature_min_, group_feature_max_;  // (5, G) each
  Tensor futures_;                     // (M, 80, 3)
};

}  // namespace up
