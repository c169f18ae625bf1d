#include "core/dictionary/dictionary_retrieval.h"

#include <Eigen/Eigenvalues>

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
constexpr int kBasis = 16;            // principal directions of the bounds
constexpr int64_t kQueryBlock = 32;   // queries per GEMM; keeps the (b, M) block in L2
constexpr int64_t kScanBlock = 32;    // entries per block maximum in the partial selections
// Float rounding of the bounds: relative to the squared norms that enter ||y_q − y_i||² (the
// GEMM expansion's error is below 1e-6 of them), and absolute on scores (all within [−1, 1]).
constexpr float kSquaredDistanceSlack = 1e-5f;
constexpr float kScoreSlack = 1e-5f;
enum WorkspaceRow { kLower, kUpper, kSimilarity, kScoreLow, kScoreHigh, kRows };

// Standardised features scaled to unit length; a zero vector stays zero (its cosine is 0).
using FeatureRow = Eigen::Matrix<float, 1, kMotionFeatures>;
using Chunk = Eigen::Array<float, kScanBlock, 1>;  // one scan block of a per-entry row
using ChunkMap = Eigen::Map<Chunk>;
using ConstChunkMap = Eigen::Map<const Chunk>;

// Largest value of a scan block, by halving (elementwise maxima vectorise; a plain reduction
// of a Map did not, and plain loops over float arrays were slower here). GCC 12 warns,
// wrongly, that AVX-512 max's undefined pass-through operand is uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
float chunk_max(const float* values) {
  const Eigen::Array<float, 16, 1> m16 = ConstChunkMap(values).head<16>().max(ConstChunkMap(values).tail<16>());
  const Eigen::Array<float, 8, 1> m8 = m16.head<8>().max(m16.tail<8>());
  const Eigen::Array<float, 4, 1> m4 = m8.head<4>().max(m8.tail<4>());
  return std::max(std::max(m4[0], m4[1]), std::max(m4[2], m4[3]));
}
#pragma GCC diagnostic pop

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

// Keeps the best K (score, entry) of entries offered in ascending order; a later entry must score
// strictly higher to displace, which breaks ties towards the lower entry. No allocation.
struct TopK {
  TopK(int k, float* scores, int32_t* entries) : k(k), scores(scores), entries(entries) {
    std::fill_n(scores, k, -std::numeric_limits<float>::infinity());
    std::fill_n(entries, k, -1);
  }
  void offer(float score, int32_t entry) {
    int slot = k - 1;
    if (!(score > scores[slot])) return;
    while (slot > 0 && score > scores[slot - 1]) {
      scores[slot] = scores[slot - 1], entries[slot] = entries[slot - 1];
      --slot;
    }
    scores[slot] = score, entries[slot] = entry;
  }
  int k;
  float* scores;
  int32_t* entries;
};

// Entries (ascending, below m) whose value is >= threshold, visiting only the blocks whose
// maximum reaches it.
void entries_at_least(const float* values, int64_t m, const std::vector<float>& maxima, float threshold,
                      std::vector<int32_t>* out) {
  out->clear();
  for (size_t block = 0; block < maxima.size(); ++block) {
    if (maxima[block] < threshold) continue;
    const int64_t end = std::min<int64_t>(m, (block + 1) * kScanBlock);
    for (int64_t i = block * kScanBlock; i < end; ++i)
      if (values[i] >= threshold) out->push_back(static_cast<int32_t>(i));
  }
}

// The k-th largest of `values` (M) given their block maxima, k <= M. The k-th largest block
// maximum t is a lower bound (k blocks reach it), so only values >= t need a partial selection.
float kth_largest(const float* values, int64_t m, const std::vector<float>& maxima, int k, RetrievalWorkspace& w) {
  float threshold = -std::numeric_limits<float>::infinity();
  if (static_cast<int64_t>(maxima.size()) >= k) {
    w.scratch.assign(maxima.begin(), maxima.end());
    std::nth_element(w.scratch.begin(), w.scratch.begin() + (k - 1), w.scratch.end(), std::greater<>());
    threshold = w.scratch[k - 1];
  }
  entries_at_least(values, m, maxima, threshold, &w.survivors);
  w.scratch.clear();
  for (int32_t i : w.survivors) w.scratch.push_back(values[i]);
  std::nth_element(w.scratch.begin(), w.scratch.begin() + (k - 1), w.scratch.end(), std::greater<>());
  return w.scratch[k - 1];
}

// Sets row[m, padded) to `value` and recomputes the last block's maximum.
void fill_padding(float* row, int64_t m, int64_t padded, float value, std::vector<float>& maxima) {
  if (m == padded) return;
  std::fill(row + m, row + padded, value);
  maxima.back() = chunk_max(row + padded - kScanBlock);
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
  projected_ = RowMatrix::Zero(padded_, kBasis);
  projected_.topRows(entries_) = histories_ * basis_.transpose();
  projected_norms_ = projected_.rowwise().squaredNorm().transpose();
  residual_norms_ = Eigen::RowVectorXf::Zero(padded_);
  const Eigen::MatrixXd basis = basis_.cast<double>();
  for (int64_t i = 0; i < entries_; ++i)  // h_i − Pᵀ y_i with the stored y_i, in double
    residual_norms_(i) = static_cast<float>(
        (histories_.row(i).cast<double>() - projected_.row(i).cast<double>() * basis).norm());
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
  w.cross.resize(kQueryBlock, padded_);
  w.rows.resize(kRows, padded_);
  for (auto* maxima : {&w.lower_maxima, &w.upper_maxima, &w.low_maxima, &w.high_maxima})
    maxima->resize(padded_ / kScanBlock);

  FeatureRow query_units;
  for (int64_t begin = 0; begin < batch; begin += kQueryBlock) {
    const int64_t rows = std::min(kQueryBlock, batch - begin);
    w.centred.topRows(rows) = queries.middleRows(begin, rows).rowwise() - mean_history_;
    w.projected.topRows(rows).noalias() = w.centred.topRows(rows) * basis_.transpose();
    w.cross.topRows(rows).noalias() = w.projected.topRows(rows) * projected_.transpose();
    for (int64_t r = 0; r < rows; ++r) {
      query_units = unit_standardised(
          compute_motion_features(query_histories.data() + (begin + r) * kHistoryValues, feature_config_), feature_mean_,
          feature_std_);
      retrieve_one(r, begin + r, query_units.data(), config, result);
    }
  }
}

void DictionaryRetriever::retrieve_one(int64_t r, int64_t q, const float* query_units, const RetrievalConfig& config,
                                       RetrievalResult& result) const {
  RetrievalWorkspace& w = result.workspace;
  const int k = config.top_k;
  const int64_t blocks = padded_ / kScanBlock;
  const float similarity_weight = 0.5f * config.alpha, distance_weight = 1.0f - config.alpha;
  const float* centred = w.centred.row(r).data();
  const float* cross = w.cross.row(r).data();
  const float projected_norm = w.projected.row(r).squaredNorm();
  const float residual = (w.centred.row(r) - w.projected.row(r) * basis_).norm();  // ρ_q
  const float residual_slack = kSquaredDistanceSlack * (projected_norm + residual * residual);
  float* lower = w.rows.row(kLower).data();
  float* upper = w.rows.row(kUpper).data();
  float* similarity = w.rows.row(kSimilarity).data();
  float* score_low = w.rows.row(kScoreLow).data();
  float* score_high = w.rows.row(kScoreHigh).data();

  // Bounds on every distance: ||y_q − y_i||² by the expansion, widened by the rounding slack.
  for (int64_t b = 0, at = 0; b < blocks; ++b, at += kScanBlock) {
    const ConstChunkMap norms(projected_norms_.data() + at), residuals(residual_norms_.data() + at);
    const Chunk projected = (projected_norm + norms - 2.0f * ConstChunkMap(cross + at)).max(0.0f);
    const Chunk slack = residual_slack + kSquaredDistanceSlack * (norms + residuals.square());
    ChunkMap low(lower + at), high(upper + at);
    low = (projected + (residual - residuals).square() - slack).max(0.0f).sqrt();
    high = (projected + (residual + residuals).square() + slack).sqrt();
    w.lower_maxima[b] = chunk_max(lower + at);
    w.upper_maxima[b] = chunk_max(upper + at);
  }
  fill_padding(lower, entries_, padded_, 0.0f, w.lower_maxima);
  fill_padding(upper, entries_, padded_, 0.0f, w.upper_maxima);

  // 1. The largest distance, from the entries that can be the farthest.
  const float largest_lower = *std::max_element(w.lower_maxima.begin(), w.lower_maxima.end());
  entries_at_least(upper, entries_, w.upper_maxima, largest_lower, &w.survivors);
  float largest = 0;
  for (int32_t i : w.survivors) largest = std::max(largest, direct_distance(centred, i));
  const float distance_scale = largest > 0 ? distance_weight / largest : 0.0f;

  // 2. Score bounds; τ = the K-th best lower bound; candidates = entries whose upper bound reaches it.
  for (int64_t b = 0, at = 0; b < blocks; ++b, at += kScanBlock) {
    Chunk cosine = query_units[0] * ConstChunkMap(unit_features_.row(0).data() + at);
    for (int f = 1; f < kMotionFeatures; ++f) cosine += query_units[f] * ConstChunkMap(unit_features_.row(f).data() + at);
    ChunkMap sim(similarity + at), low(score_low + at), high(score_high + at);
    sim = similarity_weight * (cosine + 1.0f);
    low = sim - distance_scale * ConstChunkMap(upper + at);
    high = sim - distance_scale * ConstChunkMap(lower + at);
    w.low_maxima[b] = chunk_max(score_low + at);
    w.high_maxima[b] = chunk_max(score_high + at);
  }
  constexpr float kNever = -std::numeric_limits<float>::infinity();
  fill_padding(score_low, entries_, padded_, kNever, w.low_maxima);
  fill_padding(score_high, entries_, padded_, kNever, w.high_maxima);
  const float tau = kth_largest(score_low, entries_, w.low_maxima, k, w);
  entries_at_least(score_high, entries_, w.high_maxima, tau - kScoreSlack, &w.survivors);

  // 3. The top K of the candidates, scored with direct distances.
  TopK top(k, result.scores.data() + q * k, result.indices.data() + q * k);
  for (int32_t i : w.survivors) top.offer(similarity[i] - distance_scale * direct_distance(centred, i), i);
  for (int64_t j = 0; j < k; ++j)
    std::copy_n(futures_.data() + top.entries[j] * kFutureValues, kFutureValues,
                result.futures.data() + (q * k + j) * kFutureValues);
}

Tensor DictionaryRetriever::candidate_futures(const Tensor& query_histories, const RetrievalConfig& config) const {
  return retrieve(query_histories, config).futures;
}

}  // namespace up
