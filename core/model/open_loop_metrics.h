// Open-loop metrics of one batch (ref/gameformer.md §4, with an exact angle wrap instead of fmod).
//
//   plan              (B, F, 3)     the planner head's ego plan [x, y, ψ]
//   ego_future        (B, F, 3)     ground truth
//   best_mode_mu      (B, P, F, 2)  the last level's best-mode means of the P predicted neighbours
//   neighbors_future  (B, P, F, 3)  ground truth; a step with x == 0 is invalid
//
//   planner ADE = mean_{b,t} |plan_xy − gt_xy|,  FDE = mean_b |·| at t = F
//   planner AHE = mean_{b,t} |wrap(ψ_plan − ψ_gt)|, wrap to (−π, π];  FHE at t = F
//   predictor minADE / minFDE = mean over valid neighbours (x ≠ 0 at the first future step) of
//     mean_t |pred·valid_t − gt| (invalid steps count as distance to the zero GT, i.e. 0)
// The predictor figures are NaN-free: with no valid neighbour they are 0 and valid_neighbors = 0.
#pragma once

#include "core/tensor/tensor.h"

namespace up::model {

struct OpenLoopMetrics {
  double planner_ade = 0.0;
  double planner_fde = 0.0;
  double planner_ahe = 0.0;
  double planner_fhe = 0.0;
  double predictor_ade = 0.0;
  double predictor_fde = 0.0;
  int64_t samples = 0;          // B
  int64_t valid_neighbors = 0;  // neighbours averaged by the predictor figures
};

OpenLoopMetrics open_loop_metrics(const Tensor& plan, const Tensor& ego_future, const Tensor& best_mode_mu,
                                  const Tensor& neighbors_future);

}  // namespace up::model
