#include "core/dictionary/dictionary_retrieval.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

// GCC 12 warns, wrongly, that the undefined pass-through operand of Eigen's AVX-512 max and
// rsqrt intrinsics is uninitialised.
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace up {
namespace {

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;  // 100
constexpr int kFutureValues = kFutureSteps * kFutureFeatures;     // 240
constexpr int kBasis = 16;            // principal directions of the bounds
constexpr int64_t kQueryBlock = 32;   // queries per GEMM; keeps the (b, M) block in L2
constexpr int64_t kScanBlock = 32;    // entries per block maximum in the partial selections
// Float rounding of the bounds: relative to the squared norms that enter ||y_q − y_i||² (the
// GEMM expansion's error is below 1e-6 of them), and absolute on scores (all within [−1, 1]).
constexpr float kSquaredDistanceSlack = 1e-5f;
constexpr float kScoreSlack = 1e-5f;
enum WorkspaceRow { kLower, kUpper, kSimilarity, kScoreLow, kScoreHigh, kRows };
enum GroupRow { kGroupRadius, kGroupResidualMin, kGroupResidualMax, kGroupNormBound, kGroupCentreNorm, kGroupEntries, kGroupRows };
// Rows of RetrievalWorkspace::group_bounds; the two scratch rows hold per-group temporaries.
enum GroupBoundRow { kGroupLower, kGroupUpper, kGroupScoreHigh, kGroupScoreLow, kGroupScratchA, kGroupScratchB, kGroupBoundRows };

// Standardised features scaled to unit length; a zero vector stays zero (its cosine is 0).
using FeatureRow = Eigen::Matrix<float, 1, kMotionFeatures>;
using Chunk = Eigen::Array<float, kScanBlock, 1>;  // one scan block of a per-entry row
using ChunkMap = Eigen::Map<Chunk>;
using ConstChunkMap = Eigen::Map<const Chunk>;

FeatureRow unit_standardised(const MotionFeatures& f, const MotionFeatures& mean, const MotionFeatures& std_dev) {
  FeatureRow z;
  for (int j = 0; j < kMotionFeatures; ++j) z(j) = (f[j] - mean[j]) / std_dev[j];
  const float norm = z.norm();
  return norm > 0 ? FeatureRow(z / norm) : FeatureRow::Zero();
}

// The top kBasis principal directions (kBasis, D) of the rows of `centred` (M, D), orthonormal.
RowMatrix principal_basis(const RowMatrix& centred) {
  const Eigen::MatrixXd x = centred.cast<double>();
  const Eigen::MatrixXd covariance = x.transpose() * x;  // (D, D)
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);  // ascending eigenvalues
  const int64_t d = centred.cols();
  RowMatrix basis(kBasis, d);
  for (int r = 0; r < kBasis; ++r) basis.row(r) = solver.eigenvectors().col(d - 1 - r).transpose().cast<float>();
  return basis;
}

// Keeps the best K (score, entry) of the entries offered, in any order; ties go to the lower
// dictionary entry. No allocation.
struct TopK {
  TopK(int k, float* scores, int32_t* entries) : k(k), scores(scores), entries(entries) {
    std::fill_n(scores, k, -std::numeric_limits<float>::infinity());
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

// The k-th largest of values, k <= values.size(); reorders values.
float kth_largest(std::vector<float>& values, int k) {
  std::nth_element(values.begin(), values.begin() + (k - 1), values.end(), std::greater<>());
  return values[k - 1];
}

// Orders rows [begin, end) of `points` (M, 16) and `entries` alike into a k-d tree's leaf order:
// split at a multiple of 32 rows near the median of the dimension of widest range (ties: lower
// entry), recursively, so that every aligned block of 32 rows is one leaf of nearby points.
void spatial_order(RowMatrix& points, int64_t begin, int64_t end, std::vector<int32_t>& entries) {
  if (end - begin <= kScanBlock) return;
  const auto block = points.middleRows(begin, end - begin);
  int dimension = 0;
  (block.colwise().maxCoeff() - block.colwise().minCoeff()).maxCoeff(&dimension);
  std::vector<int64_t> rows(end - begin);
  std::iota(rows.begin(), rows.end(), begin);
  const int64_t half = ((end - begin) / 2 + kScanBlock - 1) / kScanBlock * kScanBlock;
  std::nth_element(rows.begin(), rows.begin() + half, rows.end(), [&](int64_t a, int64_t b) {
    const float pa = points(a, dimension), pb = points(b, dimension);
    return pa != pb ? pa < pb : entries[a] < entries[b];
  });
  const RowMatrix moved_points = points.middleRows(begin, end - begin);
  const std::vector<int32_t> moved_entries(entries.begin() + begin, entries.begin() + end);
  for (int64_t i = 0; i < end - begin; ++i) {
    points.row(begin + i) = moved_points.row(rows[i] - begin);
    entries[begin + i] = moved_entries[rows[i] - begin];
  }
  spatial_order(points, begin, begin + half, entries);
  spatial_order(points, begin + half, end, entries);
}

}  // namespace

DictionaryRetriever::DictionaryRetriever(const TrajectoryDictionary& dictionary)
    : entries_(dictionary.size()),
      padded_((entries_ + kScanBlock - 1) / kScanBlock * kScanBlock),
      feature_config_(dictionary.config.features),
      feature_mean_(dictionary.feature_mean),
      feature_std_(dictionary.feature_std),
      unit_features_(RowMatrix::Zero(kMotionFeatures, padded_)),
      futures_(dictionary.futures) {
  if (entries_ == 0) throw std::invalid_argument("DictionaryRetriever: the dictionary is empty");
  const ConstMatrixMap histories(dictionary.histories.data(), entries_, kHistoryValues);
  mean_history_ = histories.colwise().mean();
  histories_ = histories.rowwise() - mean_history_;
  for (int64_t i = 0; i < entries_; ++i) {
    MotionFeatures f;
    std::copy_n(dictionary.features.data() + i * kMotionFeatures, kMotionFeatures, f.begin());
    unit_features_.col(i) = unit_standardised(f, feature_mean_, feature_std_).transpose();
  }
  basis_ = principal_basis(histories_);
  RowMatrix projected = histories_ * basis_.transpose();  // (M, 16)
  // Entries are kept in a spatial order (groups of 32 that lie close together), their dictionary
  // indices in entry_of_.
  entry_of_.resize(entries_);
  std::iota(entry_of_.begin(), entry_of_.end(), 0);
  spatial_order(projected, 0, entries_, entry_of_);  // reorders the rows of `projected` too
  RowMatrix ordered_histories(entries_, kHistoryValues);
  RowMatrix ordered_features = RowMatrix::Zero(kMotionFeatures, padded_);
  for (int64_t i = 0; i < entries_; ++i) {
    ordered_histories.row(i) = histories_.row(entry_of_[i]);
    ordered_features.col(i) = unit_features_.col(entry_of_[i]);
  }
  histories_ = std::move(ordered_histories);
  unit_features_ = std::move(ordered_features);
  projected_by_direction_ = RowMatrix::Zero(kBasis, padded_);
  projected_by_direction_.leftCols(entries_) = projected.transpose();
  projected_norms_ = projected_by_direction_.colwise().squaredNorm();
  residual_norms_ = Eigen::RowVectorXf::Zero(padded_);
  const Eigen::MatrixXd basis = basis_.cast<double>();
  for (int64_t i = 0; i < entries_; ++i)  // h_i − Pᵀ y_i with the stored y_i, in double
    residual_norms_(i) = static_cast<float>(
        (histories_.row(i).cast<double>() - projected.row(i).cast<double>() * basis).norm());
  summarise_groups(projected);
}

void DictionaryRetriever::summarise_groups(const RowMatrix& projected) {
  const int64_t groups = padded_ / kScanBlock;
  group_centres_.resize(groups, kBasis);
  group_rows_ = RowMatrix::Zero(kGroupRows, groups);
  group_feature_min_.resize(kMotionFeatures, groups);
  group_feature_max_.resize(kMotionFeatures, groups);
  for (int64_t g = 0; g < groups; ++g) {
    const int64_t begin = g * kScanBlock, n = std::min(kScanBlock, entries_ - begin);
    const Eigen::RowVectorXd centre = projected.middleRows(begin, n).cast<double>().colwise().mean();
    group_centres_.row(g) = centre.cast<float>();
    double radius = 0, norm_bound = 0;
    float residual_min = std::numeric_limits<float>::infinity(), residual_max = 0;
    for (int64_t i = begin; i < begin + n; ++i) {
      radius = std::max(radius, (projected.row(i).cast<double>() - group_centres_.row(g).cast<double>()).norm());
      norm_bound = std::max(norm_bound, static_cast<double>(projected_norms_(i)) +
                                            static_cast<double>(residual_norms_(i)) * residual_norms_(i));
      residual_min = std::min(residual_min, residual_norms_(i));
      residual_max = std::max(residual_max, residual_norms_(i));
    }
    // Widened so that float rounding of the stored projections cannot break the ball.
    group_rows_(kGroupRadius, g) = static_cast<float>(radius * (1 + 1e-5) + 1e-6 * std::sqrt(norm_bound));
    group_rows_(kGroupResidualMin, g) = residual_min;
    group_rows_(kGroupResidualMax, g) = residual_max;
    group_rows_(kGroupNormBound, g) = static_cast<float>(norm_bound);
    group_rows_(kGroupCentreNorm, g) = group_centres_.row(g).squaredNorm();
    group_rows_(kGroupEntries, g) = static_cast<float>(n);
    group_feature_min_.col(g) = unit_features_.middleCols(begin, n).rowwise().minCoeff();
    group_feature_max_.col(g) = unit_features_.middleCols(begin, n).rowwise().maxCoeff();
  }
}

RetrievalResult DictionaryRetriever::retrieve(const Tensor& query_histories, const RetrievalConfig& config) const {
  RetrievalResult result;
  retrieve_into(query_histories, config, &result);
  return result;
}

float DictionaryRetriever::direct_distance(const float* centred_query, int64_t entry) const {
  return (Eigen::Map<const Eigen::RowVectorXf>(centred_query, kHistoryValues) - histories_.row(entry)).norm();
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
  RetrievalWorkspace& w = result.workspace;
  w.centred.resize(kQueryBlock, kHistoryValues);
  w.projected.resize(kQueryBlock, kBasis);
  w.group_cross.resize(kQueryBlock, group_centres_.rows());
  w.rows.resize(kRows, padded_);
  w.group_bounds.resize(kGroupBoundRows, group_centres_.rows());
  w.bounded.resize(group_centres_.rows());

  FeatureRow query_units;
  for (int64_t begin = 0; begin < batch; begin += kQueryBlock) {
    const int64_t rows = std::min(kQueryBlock, batch - begin);
    w.centred.topRows(rows) = queries.middleRows(begin, rows).rowwise() - mean_history_;
    w.projected.topRows(rows).noalias() = w.centred.topRows(rows) * basis_.transpose();
    w.group_cross.topRows(rows).noalias() = w.projected.topRows(rows) * group_centres_.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      query_units = unit_standardised(
          compute_motion_features(query_histories.data() + (begin + r) * kHistoryValues, feature_config_), feature_mean_,
          feature_std_);
      retrieve_one(r, begin + r, query_units.data(), config, result);
    }
  }
}

// Per-entry distance bounds of scan block `block` for query row r (see retrieve_one).
void DictionaryRetriever::bound_block_distances(int64_t block, const QueryTerms& query, RetrievalWorkspace& w) const {
  const int64_t at = block * kScanBlock;
  Chunk cross = query.projected[0] * ConstChunkMap(projected_by_direction_.row(0).data() + at);  // y_q·y_i
  for (int direction = 1; direction < kBasis; ++direction)
    cross += query.projected[direction] * ConstChunkMap(projected_by_direction_.row(direction).data() + at);
  const ConstChunkMap norms(projected_norms_.data() + at), residuals(residual_norms_.data() + at);
  const Chunk projected = (query.projected_norm + norms - 2.0f * cross).max(0.0f);
  const Chunk slack = query.slack + kSquaredDistanceSlack * (norms + residuals.square());
  ChunkMap low(w.rows.row(kLower).data() + at), high(w.rows.row(kUpper).data() + at);
  low = (projected + (query.residual - residuals).square() - slack).max(0.0f).sqrt();
  high = (projected + (query.residual + residuals).square() + slack).sqrt();
  for (int64_t i = std::max(at, entries_); i < at + kScanBlock; ++i) low[i - at] = high[i - at] = 0.0f;  // padding
  w.bounded[block] = 1;
}

// The K-th largest lower score bound over the groups scored in step 2 (those whose upper bound
// reaches τ₀), whose maxima are in w.scratch in group order; −∞ when they hold fewer than K
// entries. The K-th largest group maximum is a lower bound (K groups reach it), so only values
// that reach it enter the partial selection.
float DictionaryRetriever::kth_largest_score(const float* score_low, float tau0, int k, RetrievalWorkspace& w) const {
  const int64_t groups = group_centres_.rows();
  std::vector<float>& maxima = w.scratch;
  float floor = -std::numeric_limits<float>::infinity();
  if (static_cast<int64_t>(maxima.size()) >= k) {
    w.selection.assign(maxima.begin(), maxima.end());
    floor = kth_largest(w.selection, k);
  }
  w.selection.clear();
  const float* g_high = w.group_bounds.row(kGroupScoreHigh).data();
  for (int64_t g = 0; g < groups; ++g) {
    if (!(g_high[g] >= tau0)) continue;
    for (int64_t i = g * kScanBlock; i < std::min(entries_, (g + 1) * kScanBlock); ++i)
      if (score_low[i] >= floor) w.selection.push_back(score_low[i]);
  }
  return static_cast<int64_t>(w.selection.size()) >= k ? kth_largest(w.selection, k) : -std::numeric_limits<float>::infinity();
}

void DictionaryRetriever::retrieve_one(int64_t r, int64_t q, const float* query_units, const RetrievalConfig& config,
                                       RetrievalResult& result) const {
  RetrievalWorkspace& w = result.workspace;
  const int k = config.top_k;
  const int64_t groups = group_centres_.rows();
  const float similarity_weight = 0.5f * config.alpha, distance_weight = 1.0f - config.alpha;
  const float* centred = w.centred.row(r).data();
  QueryTerms query;
  query.projected = w.projected.row(r).data();
  query.projected_norm = w.projected.row(r).squaredNorm();
  query.residual = (w.centred.row(r) - w.projected.row(r) * basis_).norm();  // ρ_q
  query.slack = kSquaredDistanceSlack * (query.projected_norm + query.residual * query.residual);
  std::fill(w.bounded.begin(), w.bounded.end(), 0);
  const float* lower = w.rows.row(kLower).data();
  const float* upper = w.rows.row(kUpper).data();
  float* similarity = w.rows.row(kSimilarity).data();
  float* score_low = w.rows.row(kScoreLow).data();
  float* score_high = w.rows.row(kScoreHigh).data();

  // 0. Distance bounds of whole groups: ||y_q − y_i|| lies within ||y_q − c_g|| ± radius_g (the
  // expansion's rounding widened as per entry), the residual part between the gap to
  // [ρ_min, ρ_max] and ρ_q + ρ_max.
  const float* g_lower = w.group_bounds.row(kGroupLower).data();
  const float* g_upper = w.group_bounds.row(kGroupUpper).data();
  {
    const auto group = [&](int row) { return group_rows_.row(row).array(); };
    auto bound = [&](int row) { return w.group_bounds.row(row).array(); };
    const int slack = kGroupScratchA, gap = kGroupScratchB;
    bound(slack) = query.slack + kSquaredDistanceSlack * group(kGroupNormBound);
    bound(kGroupUpper) = query.projected_norm + group(kGroupCentreNorm) - 2.0f * w.group_cross.row(r).array();  // ||y_q − c_g||²
    bound(kGroupLower) = ((bound(kGroupUpper) - bound(slack)).max(0.0f).sqrt() - group(kGroupRadius)).max(0.0f);
    bound(kGroupUpper) = (bound(kGroupUpper) + bound(slack)).max(0.0f).sqrt() + group(kGroupRadius);
    bound(gap) = (group(kGroupResidualMin) - query.residual).max(query.residual - group(kGroupResidualMax)).max(0.0f);
    bound(kGroupLower) = (bound(kGroupLower).square() + bound(gap).square() - bound(slack)).max(0.0f).sqrt();
    bound(kGroupUpper) =
        (bound(kGroupUpper).square() + (query.residual + group(kGroupResidualMax)).square() + bound(slack)).sqrt();
  }

  // 1. The largest distance: every entry of a group below the largest group lower bound is nearer
  // than some entry; in the other groups, entries whose upper bound reaches the largest lower
  // bound are measured directly.
  const float farthest_group_lower = *std::max_element(g_lower, g_lower + groups);
  float largest_lower = 0;
  for (int64_t g = 0; g < groups; ++g)
    if (g_upper[g] >= farthest_group_lower) {
      bound_block_distances(g, query, w);
      largest_lower = std::max(largest_lower, ConstChunkMap(lower + g * kScanBlock).maxCoeff());
    }
  float largest = 0;
  for (int64_t g = 0; g < groups; ++g)
    if (w.bounded[g] && g_upper[g] >= farthest_group_lower)
      for (int64_t i = g * kScanBlock; i < std::min(entries_, (g + 1) * kScanBlock); ++i)
        if (upper[i] >= largest_lower) largest = std::max(largest, direct_distance(centred, i));
  const float distance_scale = largest > 0 ? distance_weight / largest : 0.0f;

  // 2. Score bounds of whole groups (cosines bounded over the box of the group's unit features);
  // τ₀ = the best lower bound of a group of at least K entries is at most the K-th best score,
  // so groups whose upper bound is below it are skipped. In the others, per-entry bounds give
  // τ = the K-th best lower bound among them (at most the K-th best score: a subset of at least
  // K entries); candidates are the entries whose upper bound reaches τ.
  const float* g_high = w.group_bounds.row(kGroupScoreHigh).data();
  const float* g_low = w.group_bounds.row(kGroupScoreLow).data();
  {
    auto bound = [&](int row) { return w.group_bounds.row(row).array(); };
    bound(kGroupScoreHigh).setZero();
    bound(kGroupScoreLow).setZero();
    for (int f = 0; f < kMotionFeatures; ++f) {  // cosine bounds over the feature box
      bound(kGroupScratchA) = query_units[f] * group_feature_min_.row(f).array();
      bound(kGroupScratchB) = query_units[f] * group_feature_max_.row(f).array();
      bound(kGroupScoreHigh) += bound(kGroupScratchA).max(bound(kGroupScratchB));
      bound(kGroupScoreLow) += bound(kGroupScratchA).min(bound(kGroupScratchB));
    }
    bound(kGroupScoreHigh) =
        similarity_weight * (bound(kGroupScoreHigh) + 1.0f) - distance_scale * bound(kGroupLower) + kScoreSlack;
    bound(kGroupScoreLow) = similarity_weight * (bound(kGroupScoreLow) + 1.0f) - distance_scale * bound(kGroupUpper) - kScoreSlack;
  }
  constexpr float kNever = -std::numeric_limits<float>::infinity();
  // Per-entry score bounds of group g (its distance bounds first); returns their best lower bound.
  const auto score_group = [&](int64_t g) {
    if (!w.bounded[g]) bound_block_distances(g, query, w);
    const int64_t at = g * kScanBlock;
    Chunk cosine = query_units[0] * ConstChunkMap(unit_features_.row(0).data() + at);
    for (int f = 1; f < kMotionFeatures; ++f) cosine += query_units[f] * ConstChunkMap(unit_features_.row(f).data() + at);
    ChunkMap sim(similarity + at), low(score_low + at), high(score_high + at);
    sim = similarity_weight * (cosine + 1.0f);
    low = sim - distance_scale * ConstChunkMap(upper + at);
    high = sim - distance_scale * ConstChunkMap(lower + at);
    for (int64_t i = std::max(at, entries_); i < at + kScanBlock; ++i) low[i - at] = high[i - at] = kNever;  // padding
    return low.maxCoeff();
  };
  float tau0 = kNever;
  for (int64_t g = 0; g < groups; ++g)
    if (group_rows_(kGroupEntries, g) >= static_cast<float>(k)) tau0 = std::max(tau0, g_low[g]);
  // The most promising group's own K-th best lower bound is usually far tighter.
  const int64_t best = std::max_element(g_high, g_high + groups) - g_high;
  if (group_rows_(kGroupEntries, best) >= static_cast<float>(k)) {
    score_group(best);
    w.selection.assign(score_low + best * kScanBlock, score_low + (best + 1) * kScanBlock);
    tau0 = std::max(tau0, kth_largest(w.selection, k));
  }
  w.scratch.clear();
  for (int64_t g = 0; g < groups; ++g)
    if (g_high[g] >= tau0) w.scratch.push_back(score_group(g));
  const float tau = kth_largest_score(score_low, tau0, k, w);
  const float threshold = tau - kScoreSlack;

  // 3. The top K of the candidates (ascending entry order), scored with direct distances.
  TopK top(k, result.scores.data() + q * k, result.indices.data() + q * k);
  for (int64_t g = 0; g < groups; ++g) {
    if (!(g_high[g] >= tau0)) continue;
    for (int64_t i = g * kScanBlock; i < std::min(entries_, (g + 1) * kScanBlock); ++i)
      if (score_high[i] >= threshold)
        top.offer(similarity[i] - distance_scale * direct_distance(centred, i), entry_of_[i]);
  }
  for (int64_t j = 0; j < k; ++j)
    std::copy_n(futures_.data() + top.entries[j] * kFutureValues, kFutureValues,
                result.futures.data() + (q * k + j) * kFutureValues);
}

Tensor DictionaryRetriever::candidate_futures(const Tensor& query_histories, const RetrievalConfig& config) const {
  return retrieve(query_histories, config).futures;
}

}  // namespace up
