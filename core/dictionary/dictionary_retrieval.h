// History-based retrieval from the trajectory dictionary (paper eq. for S; ref/uniplanner.md §7).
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
// slack). The entries are kept in groups of 32 that lie close together in y and in the unit
// features (retrieval_groups.h); one (b, 16)·(16, G) GEMM bounds every group's distances for a
// block of queries. Per query:
//   1. the largest distance: the distances to a few extreme entries (one GEMM per block) give
//      a lower bound on it; only entries whose upper bound reaches it can be the farthest, and
//      they are measured;
//   2. group score bounds (the cosine bounded over each group's box of unit features); groups
//      are visited (roughly) best upper bound first, each raising τ, the K-th best lower score bound so
//      far (at most the K-th best score), skipping those whose upper bound is below τ;
//   3. the entries of the visited groups whose upper score bound reaches τ are scored with
//      their direct distances; the top K of them (ties: lower entry index) are the result.
// The pruning drops only entries that provably cannot be in the top K, so the result is the one
// of scoring every entry with direct distances (tests/unit/core/dictionary/dictionary_retrieval_test.cpp).
#pragma once

#include "core/dictionary/retrieval_groups.h"
#include "core/dictionary/trajectory_dictionary.h"
#include "core/tensor/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

struct RetrievalConfig {
  int top_k = 9;
  float alpha = 0.3f;
};

// Buffers of one query block, kept between calls so that a batch allocates nothing. Per-entry
// rows are padded to P = M rounded up to a multiple of 32 (one group); G = P / 32 groups.
struct RetrievalWorkspace {
  RowMatrix centred, projected;  // (b, 100) h_q − mean history, (b, 16) y_q
  RowMatrix residuals;           // (b, 100) h_q − mean − Pᵀ y_q
  RowMatrix group_cross;         // (b, G') y_q · c_g (G' = G padded to a multiple of 32)
  RowMatrix extreme_cross;       // (b, X) h_q · h_x of the extreme entries
  RowMatrix rows;                // (5, P) per query: distance bounds, similarity, score bounds (bounded groups only)
  RowMatrix group_bounds;        // (4, G') per query: distance bounds, score bounds of each group
  std::vector<uint8_t> bounded;  // (G) whether the group's per-entry distance bounds are in `rows`
  std::vector<int32_t> visit, order;  // (≤ G) groups to visit, ascending; in the order of their visit
  std::vector<float> lower_bounds;    // (K) the best lower score bounds so far
  std::vector<int32_t> pending;       // (≤ P) rows that may reach τ, to be scored directly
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

  int64_t size() const { return groups_.entries; }

 private:
  // What the per-entry bounds need of one query.
  struct QueryTerms {
    const float* centred = nullptr;    // (100) h_q − mean history
    const float* projected = nullptr;  // (16) y_q
    float projected_norm = 0;          // ||y_q||²
    float residual = 0;                // ρ_q
    float slack = 0;                   // rounding slack of the query's squared norms
  };
  void order_by_bucket(const float* g_high, float highest, float lowest, int64_t count, RetrievalWorkspace& w) const;
  // The top K of one query (row r of the block) into result row q.
  void retrieve_one(int64_t r, int64_t q, const float* query_units, const RetrievalConfig& config,
                    RetrievalResult& result) const;
  // Bit j set when row j of the group is an entry, not padding.
  uint32_t real_rows(int64_t group) const;
  float direct_distance(const float* centred_query, int64_t row) const;
  void bound_group_distances(int64_t r, const QueryTerms& query, RetrievalWorkspace& w) const;
  void bound_block_distances(int64_t group, const QueryTerms& query, RetrievalWorkspace& w) const;
  float largest_distance(int64_t r, const QueryTerms& query, RetrievalWorkspace& w) const;
  void bound_group_scores(const float* query_units, float similarity_weight, float distance_scale,
                          RetrievalWorkspace& w) const;
  void bound_block_scores(int64_t group, const QueryTerms& query, const float* query_units, float similarity_weight,
                          float distance_scale, RetrievalWorkspace& w) const;

  MotionFeatureConfig feature_config_;
  MotionFeatures feature_mean_{}, feature_std_{};
  RetrievalGroups groups_;  // the entries in group order and their bounds
  Tensor futures_;          // (M, 80, 3)
};

}  // namespace up
