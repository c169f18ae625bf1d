// The main network's loss terms (ref/gameformer.md §3, ref/uniplanner.md §5, §7).
//
//   L_Pred = Σ_levels [ GMM NLL of each agent's best mode + score CE (label smoothing 0.2) ]
//            on the levels' trajectories with invalid neighbour steps zeroed (mu and log σ, quirk 4)
//   L_Plan = SmoothL1(plan, ego_future) + SmoothL1(plan[:, F-1], ego_future[:, F-1])     (β = 1)
// Shapes: plan, ego_future (B, F, 3); neighbors_future (B, P, F, 3) with x == 0 marking an invalid
// step; levels' trajectory (B, 1+P, M, F, 4), score (B, 1+P, M).
#pragma once

#include "core/model/gmm_loss.h"
#include "core/model/prediction_decoder.h"
#include "core/nn/smooth_l1_loss.h"

#include <vector>

namespace up::model {

struct PredictionLossCache {
  std::vector<GmmLossCache> levels;
  Tensor valid;  // (B, P, F) 1 where the neighbour's future x != 0
};

struct PredictionLossResult {
  float gmm_nll = 0.0f;  // summed over levels
  float score_ce = 0.0f;
  Tensor best_mode_mu;  // (B, 1+P, F, 2) of the last level
};

PredictionLossResult prediction_loss_forward(const std::vector<DecodedLevel>& levels, const Tensor& ego_future,
                                             const Tensor& neighbors_future, PredictionLossCache* cache);
std::vector<DecodedLevel> prediction_loss_backward(float dloss, const PredictionLossCache& cache);

struct PlannerLossCache {
  SmoothL1Cache all_steps, final_step;
  Shape plan_shape;  // (B, F, 3)
};

float planner_loss_forward(const Tensor& plan, const Tensor& ego_future, PlannerLossCache* cache);
Tensor planner_loss_backward(float dloss, const PlannerLossCache& cache);  // -> dplan (B, F, 3)

}  // namespace up::model
