#include "core/dictionary/dictionary_retrieval.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

// GCC 12 warns, wrongly, that the undefined pass-through operand of Eigen's AVX-512 max and
// rsqrt intrinsics is uninitialised.
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace up {
namespace {

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;  // 100
constexpr int kFutureValues = kFutureSteps * kFutureFeatures;     // 240
constexpr int64_t kQueryBlock = 32;                               // queries per GEMM; keeps the (b, G) block in L1/L2
constexpr float kNever = -std::numeric_limits<float>::infinity();
constexpr int kOrderBuckets = 16;  // steps of the visiting order
enum WorkspaceRow { kLower, kUpper, kSimilarity, kScoreLow, kScoreHigh, kRows };
// Rows of RetrievalWorkspace::group_bounds.
enum GroupBoundRow { kGroupLower, kGroupUpper, kGroupScoreHigh, kGroupScoreLow, kGroupBoundRows };

using Chunk = Eigen::Array<float, kRetrievalGroup, 1>;  // one group's slice of a per-entry row
using ChunkMap = Eigen::Map<Chunk>;
using ConstChunkMap = Eigen::Map<const Chunk>;

// Bit j set when values[j] >= threshold, for the kRetrievalGroup (32) values of one group.
uint32_t at_least_mask(const float* values, float threshold) {
#if defined(__AVX512F__)
  const __m512 t = _mm512_set1_ps(threshold);
  uint32_t mask = 0;
  for (int j = 0; j < kRetrievalGroup; j += 16)
    mask |= static_cast<uint32_t>(_mm512_cmp_ps_mask(_mm512_loadu_ps(values + j), t, _CMP_GE_OQ)) << j;
  return mask;
#else
  uint32_t mask = 0;
  for (int j = 0; j < kRetrievalGroup; ++j) mask |= static_cast<uint32_t>(values[j] >= threshold) << j;
  return mask;
#endif
}

// Writes the indices i in [0, n) with values[i] >= threshold to out, ascending; returns their count.
int64_t indices_at_least(const float* values, int64_t n, float threshold, int32_t* out) {
  int64_t count = 0, i = 0;
#if defined(__AVX512F__)
  const __m512 t = _mm512_set1_ps(threshold);
  const __m512i step = _mm512_set1_epi32(16);
  __m512i index = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (; i + 16 <= n; i += 16, index = _mm512_add_epi32(index, step)) {
    const __mmask16 mask = _mm512_cmp_ps_mask(_mm512_loadu_ps(values + i), t, _CMP_GE_OQ);
    _mm512_mask_compressstoreu_epi32(out + count, mask, index);
    count += std::popcount(static_cast<uint32_t>(mask));
  }
#endif
  for (; i < n; ++i) {
    out[count] = static_cast<int32_t>(i);
    count += values[i] >= threshold;
  }
  return count;
}

// Keeps the best K (score, entry) of the entries offered, best first; ties go to the lower
// dictionary entry. No allocation.
struct TopK {
  TopK(int k, float* scores, int32_t* entries) : k(k), scores(scores), entries(entries) {
    std::fill_n(scores, k, kNever);
    std::fill_n(entries, k, std::numeric_limits<int32_t>::max());
  }
  static bool better(float score, int32_t entry, float than_score, int32_t than_entry) {
    return score > than_score || (score == than_score && entry < than_entry);
  }
  void offer(float score, int32_t entry) {
    int slot = k - 1;
    if (!better(score, entry, scores[slot], entries[slot])) return;
    while (slot > 0 && better(score, entry, scores[slot - 1], entries[slot - 1])) {
      scores[slot] = scores[slot - 1], entries[slot] = entries[slot - 1];
      --slot;
    }
    scores[slot] = score, entries[slot] = entry;
  }
  int k;
  float* scores;
  int32_t* entries;
};

// The K-th largest of the values offered (−∞ until K were): keeps the K largest, unordered, and
// their minimum. No allocation.
struct KthLargest {
  KthLargest(int k, float* values) : k(k), values(values) {}
  void offer(float value) {
    if (count < k) {
      values[count++] = value;
      if (count == k) kth = *std::min_element(values, values + k);
    } else if (value > kth) {
      *std::min_element(values, values + k) = value;
      kth = *std::min_element(values, values + k);
    }
  }
  int k, count = 0;
  float* values;
  float kth = kNever;
};

}  // namespace

DictionaryRetriever::DictionaryRetriever(const TrajectoryDictionary& dictionary)
    : feature_config_(dictionary.config.features),
      feature_mean_(dictionary.feature_mean),
      feature_std_(dictionary.feature_std),
      groups_(dictionary),
      futures_(dictionary.futures) {}

RetrievalResult DictionaryRetriever::retrieve(const Tensor& query_histories, const RetrievalConfig& config) const {
  RetrievalResult result;
  retrieve_into(query_histories, config, &result);
  return result;
}

uint32_t DictionaryRetriever::real_rows(int64_t group) const {
  const int64_t real = std::min(kRetrievalGroup, groups_.entries - group * kRetrievalGroup);
  return real == kRetrievalGroup ? ~0u : (1u << real) - 1;
}

float DictionaryRetriever::direct_distance(const float* centred_query, int64_t row) const {
  return (Eigen::Map<const Eigen::RowVectorXf>(centred_query, kHistoryValues) - groups_.histories.row(row)).norm();
}

void DictionaryRetriever::retrieve_into(const Tensor& query_histories, const RetrievalConfig& config,
                                        RetrievalResult* result_ptr) const {
  check_shape(query_histories, {-1, kHistorySteps, kHistoryFeatures}, "DictionaryRetriever::retrieve",
              "query_histories");
  if (config.top_k < 1 || config.top_k > size())
    throw std::invalid_argument("DictionaryRetriever::retrieve: top_k must be in [1, " + std::to_string(size()) +
                                "], got " + std::to_string(config.top_k));
  if (!(config.alpha >= 0 && config.alpha <= 1))
    throw std::invalid_argument("DictionaryRetriever::retrieve: alpha must be in [0, 1]");
  const int64_t batch = query_histories.dim(0), k = config.top_k, groups = groups_.groups();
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
  RetrievalWorkspace& w = result.workspace;
  w.centred.resize(kQueryBlock, kHistoryValues);
  w.projected.resize(kQueryBlock, kRetrievalBasis);
  w.residuals.resize(kQueryBlock, kHistoryValues);
  w.group_cross.resize(kQueryBlock, groups_.padded_groups());
  w.extreme_cross.resize(kQueryBlock, groups_.extreme_histories.rows());
  w.rows.resize(kRows, groups_.padded);
  w.group_bounds.resize(kGroupBoundRows, groups_.padded_groups());
  w.bounded.resize(groups);
  w.visit.resize(groups);
  w.order.resize(groups);
  w.lower_bounds.resize(k);
  w.pending.reserve(groups_.padded);

  FeatureRow query_units;
  for (int64_t begin = 0; begin < batch; begin += kQueryBlock) {
    const int64_t rows = std::min(kQueryBlock, batch - begin);
    w.centred.topRows(rows) = queries.middleRows(begin, rows).rowwise() - groups_.mean_history;
    w.projected.topRows(rows).noalias() = w.centred.topRows(rows) * groups_.basis.transpose();
    w.residuals.topRows(rows) = w.centred.topRows(rows);
    w.residuals.topRows(rows).noalias() -= w.projected.topRows(rows) * groups_.basis;
    w.group_cross.topRows(rows).noalias() = w.projected.topRows(rows) * groups_.group_centres.transpose();
    w.extreme_cross.topRows(rows).noalias() = w.centred.topRows(rows) * groups_.extreme_histories.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      query_units = unit_standardised(
          compute_motion_features(query_histories.data() + (begin + r) * kHistoryValues, feature_config_),
          feature_mean_, feature_std_);
      retrieve_one(r, begin + r, query_units.data(), config, result);
    }
  }
}

// Distance bounds of whole groups for query row r: ||y_q − y_i|| lies within ||y_q − c_g|| ±
// radius_g (the expansion's rounding widened as per entry), the residual part between the gap
// to [ρ_min, ρ_max] and ρ_q + ρ_max. In chunks of 32 groups.
void DictionaryRetriever::bound_group_distances(int64_t r, const QueryTerms& query, RetrievalWorkspace& w) const {
  for (int64_t at = 0; at < groups_.padded_groups(); at += kRetrievalGroup) {
    const auto group = [&](int row) { return ConstChunkMap(groups_.group_rows.row(row).data() + at); };
    const Chunk slack = query.slack + kSquaredDistanceSlack * group(kGroupNormBound);
    const Chunk centre = query.projected_norm + group(kGroupCentreNorm) -
                         2.0f * ConstChunkMap(w.group_cross.row(r).data() + at);  // ||y_q − c_g||²
    const Chunk lower = ((centre - slack).max(0.0f).sqrt() - group(kGroupRadius)).max(0.0f);
    const Chunk upper = (centre + slack).max(0.0f).sqrt() + group(kGroupRadius);
    const Chunk gap =
        (group(kGroupResidualMin) - query.residual).max(query.residual - group(kGroupResidualMax)).max(0.0f);
    ChunkMap(w.group_bounds.row(kGroupLower).data() + at) = (lower.square() + gap.square() - slack).max(0.0f).sqrt();
    ChunkMap(w.group_bounds.row(kGroupUpper).data() + at) =
        (upper.square() + (query.residual + group(kGroupResidualMax)).square() + slack).sqrt();
  }
}

// Per-entry distance bounds of one group (see the header).
void DictionaryRetriever::bound_block_distances(int64_t group, const QueryTerms& query, RetrievalWorkspace& w) const {
  const int64_t at = group * kRetrievalGroup;
  const auto direction = [&](int d) { return ConstChunkMap(groups_.projected_by_direction.row(d).data() + at); };
  Chunk cross = query.projected[0] * direction(0);  // y_q·y_i
  for (int d = 1; d < kRetrievalBasis; ++d) cross += query.projected[d] * direction(d);
  const ConstChunkMap norms(groups_.projected_norms.data() + at), residuals(groups_.residual_norms.data() + at);
  const Chunk projected = (query.projected_norm + norms - 2.0f * cross).max(0.0f);
  const Chunk slack = query.slack + kSquaredDistanceSlack * (norms + residuals.square());
  ChunkMap low(w.rows.row(kLower).data() + at), high(w.rows.row(kUpper).data() + at);
  low = (projected + (query.residual - residuals).square() - slack).max(0.0f).sqrt();
  high = (projected + (query.residual + residuals).square() + slack).sqrt();
  w.bounded[group] = 1;
}

// The largest distance max_j ||h_q − h_j||, measured directly: it is at least the extreme
// entries' (from the block's GEMM, less its rounding slack); only groups whose upper bound
// reaches the largest distance known can hold a farther entry, and in them only the entries
// whose upper bound reaches it are measured.
float DictionaryRetriever::largest_distance(int64_t r, const QueryTerms& query, RetrievalWorkspace& w) const {
  const float query_norm = Eigen::Map<const Eigen::RowVectorXf>(query.centred, kHistoryValues).squaredNorm();
  const float extreme_squared =
      query_norm + (groups_.extreme_norms.array() - 2.0f * w.extreme_cross.row(r).array()).maxCoeff();
  const float slack = kSquaredDistanceSlack * (query_norm + groups_.extreme_norms.maxCoeff());
  const float at_least = std::sqrt(std::max(0.0f, extreme_squared - slack));
  float largest = 0;  // of the entries measured
  const int64_t candidates =
      indices_at_least(w.group_bounds.row(kGroupUpper).data(), groups_.groups(), at_least, w.visit.data());
  const float* upper = w.rows.row(kUpper).data();
  for (int64_t c = 0; c < candidates; ++c) {
    const int64_t g = w.visit[c];
    const float threshold = std::max(at_least, largest);
    if (!(w.group_bounds(kGroupUpper, g) >= threshold)) continue;
    bound_block_distances(g, query, w);
    for (uint32_t mask = at_least_mask(upper + g * kRetrievalGroup, threshold) & real_rows(g); mask != 0;
         mask &= mask - 1) {
      const int64_t row = g * kRetrievalGroup + std::countr_zero(mask);
      largest = std::max(largest, direct_distance(query.centred, row));
    }
  }
  return largest;
}

// Score bounds of whole groups, the cosines bounded over the box of the group's unit features.
// In chunks of 32 groups.
void DictionaryRetriever::bound_group_scores(const float* query_units, float similarity_weight, float distance_scale,
                                             RetrievalWorkspace& w) const {
  for (int64_t at = 0; at < groups_.padded_groups(); at += kRetrievalGroup) {
    const auto feature = [&](const RowMatrix& rows, int f) { return ConstChunkMap(rows.row(f).data() + at); };
    Chunk high = Chunk::Zero(), low = Chunk::Zero();
    for (int f = 0; f < kMotionFeatures; ++f) {
      const Chunk a = query_units[f] * feature(groups_.group_feature_min, f);  // the box's two corners
      const Chunk b = query_units[f] * feature(groups_.group_feature_max, f);
      high += a.max(b);
      low += a.min(b);
    }
    ChunkMap(w.group_bounds.row(kGroupScoreHigh).data() + at) =
        similarity_weight * (high + 1.0f) -
        distance_scale * ConstChunkMap(w.group_bounds.row(kGroupLower).data() + at) + kScoreSlack;
    ChunkMap(w.group_bounds.row(kGroupScoreLow).data() + at) =
        similarity_weight * (low + 1.0f) - distance_scale * ConstChunkMap(w.group_bounds.row(kGroupUpper).data() + at) -
        kScoreSlack;
  }
}

// Per-entry similarity and score bounds of one group (its distance bounds first).
void DictionaryRetriever::bound_block_scores(int64_t group, const QueryTerms& query, const float* query_units,
                                             float similarity_weight, float distance_scale,
                                             RetrievalWorkspace& w) const {
  if (!w.bounded[group]) bound_block_distances(group, query, w);
  const int64_t at = group * kRetrievalGroup;
  const auto feature = [&](int f) { return ConstChunkMap(groups_.unit_features.row(f).data() + at); };
  Chunk cosine = query_units[0] * feature(0);
  for (int f = 1; f < kMotionFeatures; ++f) cosine += query_units[f] * feature(f);
  ChunkMap similarity(w.rows.row(kSimilarity).data() + at);
  ChunkMap low(w.rows.row(kScoreLow).data() + at), high(w.rows.row(kScoreHigh).data() + at);
  similarity = similarity_weight * (cosine + 1.0f);
  low = similarity - distance_scale * ConstChunkMap(w.rows.row(kUpper).data() + at);
  high = similarity - distance_scale * ConstChunkMap(w.rows.row(kLower).data() + at);
}

// w.order = the `count` groups of w.visit by decreasing upper score bound, within
// kOrderBuckets equal steps from `highest` down to `lowest` (a counting sort: exact order
// matters less than its cost).
void DictionaryRetriever::order_by_bucket(const float* g_high, float highest, float lowest, int64_t count,
                                          RetrievalWorkspace& w) const {
  std::array<int32_t, kOrderBuckets + 1> starts{};
  const float per_bucket = kOrderBuckets / std::max(highest - lowest, std::numeric_limits<float>::min());
  const auto bucket = [&](int32_t g) {
    return std::clamp(static_cast<int>((highest - g_high[g]) * per_bucket), 0, kOrderBuckets - 1);
  };
  for (int64_t v = 0; v < count; ++v) ++starts[bucket(w.visit[v]) + 1];
  std::partial_sum(starts.begin(), starts.end(), starts.begin());
  for (int64_t v = 0; v < count; ++v) w.order[starts[bucket(w.visit[v])]++] = w.visit[v];
}

void DictionaryRetriever::retrieve_one(int64_t r, int64_t q, const float* query_units, const RetrievalConfig& config,
                                       RetrievalResult& result) const {
  RetrievalWorkspace& w = result.workspace;
  const int k = config.top_k;
  const int64_t groups = groups_.groups();
  const float similarity_weight = 0.5f * config.alpha, distance_weight = 1.0f - config.alpha;
  QueryTerms query;
  query.centred = w.centred.row(r).data();
  query.projected = w.projected.row(r).data();
  query.projected_norm = w.projected.row(r).squaredNorm();
  query.residual = w.residuals.row(r).norm();  // ρ_q
  query.slack = kSquaredDistanceSlack * (query.projected_norm + query.residual * query.residual);
  std::fill(w.bounded.begin(), w.bounded.end(), 0);

  const float* similarity = w.rows.row(kSimilarity).data();
  const float* score_low = w.rows.row(kScoreLow).data();
  const float* score_high = w.rows.row(kScoreHigh).data();

  // 1. The normaliser.
  bound_group_distances(r, query, w);
  const float largest = largest_distance(r, query, w);
  const float distance_scale = largest > 0 ? distance_weight / largest : 0.0f;

  // 2. τ, at most the K-th best score: the best lower bound of a group of at least K entries,
  // then the K-th best per-entry lower bound of the groups visited. The most promising group
  // is visited first, then, roughly best first, the others whose upper bound still reaches τ.
  bound_group_scores(query_units, similarity_weight, distance_scale, w);
  const float* g_high = w.group_bounds.row(kGroupScoreHigh).data();
  const int64_t full_groups = groups_.entries / kRetrievalGroup;  // groups of 32 entries
  float tau = k <= kRetrievalGroup && full_groups > 0 ? w.group_bounds.row(kGroupScoreLow).head(full_groups).maxCoeff()
                                                      : kNever;
  KthLargest lower_bounds(k, w.lower_bounds.data());
  w.pending.clear();
  const auto visit = [&](int64_t g) {
    bound_block_scores(g, query, query_units, similarity_weight, distance_scale, w);
    const int64_t at = g * kRetrievalGroup;
    for (uint32_t mask = at_least_mask(score_low + at, lower_bounds.kth) & real_rows(g); mask != 0; mask &= mask - 1)
      lower_bounds.offer(score_low[at + std::countr_zero(mask)]);
    tau = std::max(tau, lower_bounds.kth);
    for (uint32_t mask = at_least_mask(score_high + at, tau - kScoreSlack) & real_rows(g); mask != 0; mask &= mask - 1)
      w.pending.push_back(static_cast<int32_t>(at + std::countr_zero(mask)));
  };
  Eigen::Index best = 0;  // the group of the highest upper bound
  const float highest = Eigen::Map<const Eigen::RowVectorXf>(g_high, groups).maxCoeff(&best);
  visit(best);
  const int64_t visits = indices_at_least(g_high, groups, tau - kScoreSlack, w.visit.data());
  order_by_bucket(g_high, highest, tau - kScoreSlack, visits, w);
  for (int64_t v = 0; v < visits; ++v) {
    const int32_t g = w.order[v];
    if (g != best && g_high[g] >= tau - kScoreSlack) visit(g);
  }

  // 3. The top K of the entries that may reach τ, scored with their direct distances (their
  // history rows are fetched from memory all at once first).
  const auto candidates = std::remove_if(w.pending.begin(), w.pending.end(),
                                         [&](int32_t row) { return !(score_high[row] >= tau - kScoreSlack); });
  w.pending.erase(candidates, w.pending.end());
  for (const int32_t row : w.pending)
    for (int line = 0; line < kHistoryValues; line += 16) __builtin_prefetch(groups_.histories.row(row).data() + line);
  TopK top(k, result.scores.data() + q * k, result.indices.data() + q * k);
  for (const int32_t row : w.pending)
    top.offer(similarity[row] - distance_scale * direct_distance(query.centred, row), groups_.entry_of[row]);
  for (int64_t j = 0; j < k; ++j)
    std::copy_n(futures_.data() + top.entries[j] * kFutureValues, kFutureValues,
                result.futures.data() + (q * k + j) * kFutureValues);
}

}  // namespace up
