// The dictionary's entries as the retriever searches them (dictionary_retrieval.h): centred
// histories split into a principal-subspace projection and a residual, kept in groups of 32
// entries that lie close together, with what bounds the distances and cosines of a whole group.
//
// Group order: the leaf order of a k-d tree over the joint points [y_i, λ·u_i] (y the 16
// principal coordinates, u the unit standardised features, λ = kFeatureWeight times the RMS
// norm of the centred histories: the score weighs a change of u against one of the distance
// divided by the largest distance), split at multiples of 32 rows near the median of the
// dimension of widest range, so that every aligned block of 32 rows is one leaf. Grouping in
// both spaces keeps each group's box of unit features small, which bounds its cosines.
#pragma once

#include "core/dictionary/motion_features.h"
#include "core/dictionary/trajectory_dictionary.h"
#include "core/tensor/tensor.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace up {

constexpr int kRetrievalBasis = 16;      // principal directions of the bounds
constexpr int64_t kRetrievalGroup = 32;  // entries per group
// Float rounding of the bounds: relative to the squared norms that enter ||y_q − y_i||² (the
// GEMM expansion's error is below 1e-6 of them), and absolute on scores (all within [−1, 1]).
constexpr float kSquaredDistanceSlack = 1e-5f;
constexpr float kScoreSlack = 1e-5f;

// Rows of RetrievalGroups::group_rows.
enum GroupRow { kGroupRadius, kGroupResidualMin, kGroupResidualMax, kGroupNormBound, kGroupCentreNorm, kGroupRows };

using FeatureRow = Eigen::Matrix<float, 1, kMotionFeatures>;
// Standardised features (f − mean) / std scaled to unit length; a zero vector stays zero (its
// cosine is 0).
FeatureRow unit_standardised(const MotionFeatures& f, const MotionFeatures& mean, const MotionFeatures& std_dev);

struct RetrievalGroups {
  explicit RetrievalGroups(const TrajectoryDictionary& dictionary);

  int64_t groups() const { return padded / kRetrievalGroup; }  // G
  // G rounded up to a multiple of kRetrievalGroup: the per-group rows are padded to it (with
  // zeros) so that they are scanned in chunks of 32 groups.
  int64_t padded_groups() const { return (groups() + kRetrievalGroup - 1) / kRetrievalGroup * kRetrievalGroup; }

  int64_t entries = 0;                 // M
  int64_t padded = 0;                  // P: M rounded up to a multiple of kRetrievalGroup
  std::vector<int32_t> entry_of;       // (M) dictionary entry of each row below (group order)
  Eigen::RowVectorXf mean_history;     // (100) mean over the entries
  RowMatrix histories;                 // (M, 100) centred by mean_history
  RowMatrix unit_features;             // (5, P) unit standardised features by column (zero past M)
  RowMatrix basis;                     // (16, 100) top principal directions of histories, orthonormal rows
  RowMatrix projected_by_direction;    // (16, P) y_i = P h_i by column (zero past M)
  Eigen::RowVectorXf projected_norms;  // (P) ||y_i||²
  Eigen::RowVectorXf residual_norms;   // (P) ρ_i = ||h_i − Pᵀ y_i||
  // Per group g: centre c_g of its y_i; (rows of group_rows) the ball radius max ||y_i − c_g||,
  // min and max ρ_i, max ||y_i||² + ρ_i², ||c_g||²; the box of its unit features.
  // Padded to G' = padded_groups() with zeros.
  RowMatrix group_centres;                         // (G', 16)
  RowMatrix group_rows;                            // (kGroupRows, G')
  RowMatrix group_feature_min, group_feature_max;  // (5, G') each
  // The entries extreme along each principal direction and farthest from the mean: the farthest
  // entry from a query is a vertex of the entries' convex hull, and usually one of these.
  RowMatrix extreme_histories;       // (X, 100) their rows of histories
  Eigen::RowVectorXf extreme_norms;  // (X) their squared norms

 private:
  void summarise_groups();
  void choose_extremes();
};

}  // namespace up
