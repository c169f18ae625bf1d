#include "core/model/model_losses.h"

#include "core/tensor/tensor_ops.h"

namespace up::model {

PredictionLossResult prediction_loss_forward(const std::vector<DecodedLevel>& levels, const Tensor& ego_future,
                                             const Tensor& neighbors_future, PredictionLossCache* cache) {
  const int64_t B = ego_future.dim(0), F = ego_future.dim(1), P = neighbors_future.dim(1);
  check_shape(neighbors_future, {B, P, F, 3}, "prediction_loss", "neighbors_future");
  const Tensor ego = ego_future.reshaped({B, 1, F, 3});
  const Tensor gt = concat({&ego, &neighbors_future}, 1);  // (B, 1+P, F, 3)
  Tensor valid({B, P, F});
  for (int64_t i = 0; i < valid.numel(); ++i) valid[i] = neighbors_future[i * 3] != 0.0f ? 1.0f : 0.0f;

  PredictionLossResult result;
  if (cache) cache->levels.resize(levels.size());
  for (size_t k = 0; k < levels.size(); ++k) {
    Tensor masked = levels[k].trajectory;  // (B, 1+P, M, F, 4); the ego row is never masked
    check_shape(masked, {B, P + 1, -1, F, 4}, "prediction_loss", "trajectory");
    const int64_t M = masked.dim(2);
    for (int64_t b = 0; b < B; ++b)
      for (int64_t n = 1; n <= P; ++n)
        for (int64_t m = 0; m < M; ++m)
          for (int64_t t = 0; t < F; ++t)
            if (valid[(b * P + n - 1) * F + t] == 0.0f)
              for (int64_t j = 0; j < 4; ++j) masked[((((b * (P + 1) + n) * M + m) * F) + t) * 4 + j] = 0.0f;
    GmmLossResult r =
        gmm_loss_forward(masked, levels[k].score, gt, GmmLossConfig{}, cache ? &cache->levels[k] : nullptr);
    result.gmm_nll += r.gmm_nll;
    result.score_ce += r.score_ce;
    result.best_mode_mu = std::move(r.best_mode_mu);
  }
  if (cache) cache->valid = std::move(valid);
  return result;
}

std::vector<DecodedLevel> prediction_loss_backward(float dloss, const PredictionLossCache& cache) {
  std::vector<DecodedLevel> grads;
  const Tensor& valid = cache.valid;
  const int64_t B = valid.dim(0), P = valid.dim(1), F = valid.dim(2);
  for (const GmmLossCache& level : cache.levels) {
    GmmLossGrads g = gmm_loss_backward(dloss, level);
    const int64_t M = g.gmm.dim(2);
    for (int64_t b = 0; b < B; ++b)  // the masking multiplied invalid steps by 0
      for (int64_t n = 1; n <= P; ++n)
        for (int64_t m = 0; m < M; ++m)
          for (int64_t t = 0; t < F; ++t)
            if (valid[(b * P + n - 1) * F + t] == 0.0f)
              for (int64_t j = 0; j < 4; ++j) g.gmm[((((b * (P + 1) + n) * M + m) * F) + t) * 4 + j] = 0.0f;
    grads.push_back({std::move(g.gmm), std::move(g.scores)});
  }
  return grads;
}

float planner_loss_forward(const Tensor& plan, const Tensor& ego_future, PlannerLossCache* cache) {
  check_shape(ego_future, plan.shape(), "planner_loss", "ego_future");
  const int64_t F = plan.dim(1);
  const Tensor last_plan = slice(plan, 1, F - 1, F);
  const Tensor last_gt = slice(ego_future, 1, F - 1, F);
  float loss = smooth_l1_forward(plan, ego_future, cache ? &cache->all_steps : nullptr, "planner_loss");
  loss += smooth_l1_forward(last_plan, last_gt, cache ? &cache->final_step : nullptr, "planner_loss final step");
  if (cache) cache->plan_shape = plan.shape();
  return loss;
}

Tensor planner_loss_backward(float dloss, const PlannerLossCache& cache) {
  Tensor dplan = smooth_l1_backward(dloss, cache.all_steps);
  const Tensor dlast = smooth_l1_backward(dloss, cache.final_step);
  const int64_t F = cache.plan_shape[1];
  Tensor dfinal = slice_backward(dlast, cache.plan_shape, 1, F - 1);
  dplan.vector() += dfinal.vector();
  return dplan;
}

}  // namespace up::model
