#include "core/dictionary/retrieval_groups.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace up {
namespace {

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;     // 100
constexpr int kJointDimensions = kRetrievalBasis + kMotionFeatures;  // [y, λ·u]
// λ / RMS history norm: at α = 0.3 a cosine change of c moves the score as much as a distance
// change of c · (α/2) / (1 − α) ≈ 0.2 c times the largest distance, which is a few RMS norms.
constexpr double kFeatureWeight = 0.5;
constexpr int kFarthestFromMean = 8;  // extremes besides those along the principal directions

// The top kRetrievalBasis principal directions (kRetrievalBasis, D) of the rows of `centred`
// (M, D), orthonormal.
RowMatrix principal_basis(const RowMatrix& centred) {
  const Eigen::MatrixXd x = centred.cast<double>();
  const Eigen::MatrixXd covariance = x.transpose() * x;                     // (D, D)
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);  // ascending eigenvalues
  const int64_t d = centred.cols();
  RowMatrix basis(kRetrievalBasis, d);
  for (int r = 0; r < kRetrievalBasis; ++r)
    basis.row(r) = solver.eigenvectors().col(d - 1 - r).transpose().cast<float>();
  return basis;
}

// Orders rows [begin, end) of `points` (M, d) and `entries` alike into a k-d tree's leaf order:
// split at a multiple of kRetrievalGroup rows near the median of the dimension of widest range
// (ties: lower entry), recursively.
void spatial_order(RowMatrix& points, int64_t begin, int64_t end, std::vector<int32_t>& entries) {
  if (end - begin <= kRetrievalGroup) return;
  const auto block = points.middleRows(begin, end - begin);
  int dimension = 0;
  (block.colwise().maxCoeff() - block.colwise().minCoeff()).maxCoeff(&dimension);
  std::vector<int64_t> rows(end - begin);
  std::iota(rows.begin(), rows.end(), begin);
  const int64_t half = ((end - begin) / 2 + kRetrievalGroup - 1) / kRetrievalGroup * kRetrievalGroup;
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

FeatureRow unit_standardised(const MotionFeatures& f, const MotionFeatures& mean, const MotionFeatures& std_dev) {
  FeatureRow z;
  for (int j = 0; j < kMotionFeatures; ++j) z(j) = (f[j] - mean[j]) / std_dev[j];
  const float norm = z.norm();
  return norm > 0 ? FeatureRow(z / norm) : FeatureRow::Zero();
}

RetrievalGroups::RetrievalGroups(const TrajectoryDictionary& dictionary)
    : entries(dictionary.size()), padded((entries + kRetrievalGroup - 1) / kRetrievalGroup * kRetrievalGroup) {
  if (entries == 0) throw std::invalid_argument("DictionaryRetriever: the dictionary is empty");
  const ConstMatrixMap raw_histories(dictionary.histories.data(), entries, kHistoryValues);
  mean_history = raw_histories.colwise().mean();
  const RowMatrix centred = raw_histories.rowwise() - mean_history;  // (M, 100) in dictionary order
  RowMatrix units(kMotionFeatures, entries);                         // (5, M) in dictionary order
  for (int64_t i = 0; i < entries; ++i) {
    MotionFeatures f;
    std::copy_n(dictionary.features.data() + i * kMotionFeatures, kMotionFeatures, f.begin());
    units.col(i) = unit_standardised(f, dictionary.feature_mean, dictionary.feature_std).transpose();
  }
  basis = principal_basis(centred);
  const RowMatrix projected = centred * basis.transpose();  // (M, 16)

  const float feature_weight = static_cast<float>(
      kFeatureWeight * std::sqrt(centred.cast<double>().squaredNorm() / static_cast<double>(entries)));
  RowMatrix joint(entries, kJointDimensions);  // (M, 21) [y, λ·u]
  joint << projected, feature_weight * units.transpose();
  entry_of.resize(entries);
  std::iota(entry_of.begin(), entry_of.end(), 0);
  spatial_order(joint, 0, entries, entry_of);

  histories.resize(entries, kHistoryValues);
  unit_features = RowMatrix::Zero(kMotionFeatures, padded);
  projected_by_direction = RowMatrix::Zero(kRetrievalBasis, padded);
  residual_norms = Eigen::RowVectorXf::Zero(padded);
  const Eigen::MatrixXd basis_double = basis.cast<double>();
  for (int64_t row = 0; row < entries; ++row) {
    const int32_t entry = entry_of[row];
    histories.row(row) = centred.row(entry);
    unit_features.col(row) = units.col(entry);
    projected_by_direction.col(row) = projected.row(entry).transpose();
    // h_i − Pᵀ y_i with the stored y_i, in double
    residual_norms(row) = static_cast<float>(
        (centred.row(entry).cast<double>() - projected.row(entry).cast<double>() * basis_double).norm());
  }
  projected_norms = projected_by_direction.colwise().squaredNorm();
  summarise_groups();
  choose_extremes();
}

void RetrievalGroups::summarise_groups() {
  group_centres = RowMatrix::Zero(padded_groups(), kRetrievalBasis);
  group_rows = RowMatrix::Zero(kGroupRows, padded_groups());
  group_feature_min = RowMatrix::Zero(kMotionFeatures, padded_groups());
  group_feature_max = RowMatrix::Zero(kMotionFeatures, padded_groups());
  for (int64_t g = 0; g < groups(); ++g) {
    const int64_t begin = g * kRetrievalGroup, n = std::min(kRetrievalGroup, entries - begin);
    const Eigen::MatrixXd y = projected_by_direction.middleCols(begin, n).cast<double>();  // (16, n)
    group_centres.row(g) = y.rowwise().mean().transpose().cast<float>();
    const Eigen::VectorXd centre = group_centres.row(g).transpose().cast<double>();
    double radius = 0, norm_bound = 0;
    float residual_min = std::numeric_limits<float>::infinity(), residual_max = 0;
    for (int64_t j = 0; j < n; ++j) {
      const int64_t i = begin + j;
      radius = std::max(radius, (y.col(j) - centre).norm());
      norm_bound = std::max(norm_bound, static_cast<double>(projected_norms(i)) +
                                            static_cast<double>(residual_norms(i)) * residual_norms(i));
      residual_min = std::min(residual_min, residual_norms(i));
      residual_max = std::max(residual_max, residual_norms(i));
    }
    // Widened so that float rounding of the stored projections cannot break the ball.
    group_rows(kGroupRadius, g) = static_cast<float>(radius * (1 + 1e-5) + 1e-6 * std::sqrt(norm_bound));
    group_rows(kGroupResidualMin, g) = residual_min;
    group_rows(kGroupResidualMax, g) = residual_max;
    group_rows(kGroupNormBound, g) = static_cast<float>(norm_bound);
    group_rows(kGroupCentreNorm, g) = group_centres.row(g).squaredNorm();
    group_feature_min.col(g) = unit_features.middleCols(begin, n).rowwise().minCoeff();
    group_feature_max.col(g) = unit_features.middleCols(begin, n).rowwise().maxCoeff();
  }
}

void RetrievalGroups::choose_extremes() {
  const auto y = projected_by_direction.leftCols(entries);  // (16, M)
  std::vector<int32_t> extreme_rows;                        // (X) rows of histories
  for (int direction = 0; direction < kRetrievalBasis; ++direction) {
    Eigen::Index low = 0, high = 0;
    y.row(direction).minCoeff(&low);
    y.row(direction).maxCoeff(&high);
    extreme_rows.push_back(static_cast<int32_t>(low));
    extreme_rows.push_back(static_cast<int32_t>(high));
  }
  std::vector<int32_t> by_norm(entries);
  std::iota(by_norm.begin(), by_norm.end(), 0);
  const int64_t farthest = std::min<int64_t>(kFarthestFromMean, entries);
  const auto norm = [&](int32_t row) { return projected_norms(row) + residual_norms(row) * residual_norms(row); };
  std::partial_sort(by_norm.begin(), by_norm.begin() + farthest, by_norm.end(),
                    [&](int32_t a, int32_t b) { return norm(a) != norm(b) ? norm(a) > norm(b) : a < b; });
  extreme_rows.insert(extreme_rows.end(), by_norm.begin(), by_norm.begin() + farthest);
  std::sort(extreme_rows.begin(), extreme_rows.end());
  extreme_rows.erase(std::unique(extreme_rows.begin(), extreme_rows.end()), extreme_rows.end());
  extreme_histories.resize(static_cast<int64_t>(extreme_rows.size()), histories.cols());
  for (size_t x = 0; x < extreme_rows.size(); ++x) extreme_histories.row(x) = histories.row(extreme_rows[x]);
  extreme_norms = extreme_histories.rowwise().squaredNorm().transpose();
}

}  // namespace up
