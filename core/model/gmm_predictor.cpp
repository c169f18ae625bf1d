#include "core/model/gmm_predictor.h"

#include "core/model/attention_blocks.h"

namespace up::model {

GmmPredictor::GmmPredictor(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : gaussian_0_(store, prefix + ".gaussian.0", {.in_features = config.d, .out_features = 2 * config.d}, rng),
      gaussian_3_(store, prefix + ".gaussian.3", {.in_features = 2 * config.d, .out_features = config.future * 4}, rng),
      score_0_(store, prefix + ".score.0", {.in_features = config.d, .out_features = config.d / 4}, rng),
      score_2_(store, prefix + ".score.2", {.in_features = config.d / 4, .out_features = 1}, rng),
      dropout_(prefix + ".gaussian.2", {.p = config.dropout}) {}

GmmPrediction GmmPredictor::forward(const Tensor& x, const DropoutStep& step, GmmPredictorCache* cache) const {
  const bool keep = cache != nullptr;
  Tensor g = gaussian_0_.forward(x, keep ? &cache->gaussian_0 : nullptr);
  g = activation_forward(Activation::kElu, std::move(g), keep ? &cache->gaussian_elu : nullptr);
  dropout_.forward_inplace(g, step, keep ? &cache->dropout : nullptr);
  Tensor s = score_0_.forward(x, keep ? &cache->score_0 : nullptr);
  s = activation_forward(Activation::kElu, std::move(s), keep ? &cache->score_elu : nullptr);
  return {gaussian_3_.forward(std::move(g), keep ? &cache->gaussian_3 : nullptr),
          score_2_.forward(std::move(s), keep ? &cache->score_2 : nullptr)};
}

Tensor GmmPredictor::backward(const Tensor& dtrajectory, const Tensor& dscore, const GmmPredictorCache& cache) const {
  Tensor dg = gaussian_3_.backward(dtrajectory, cache.gaussian_3, true);
  dropout_.backward_inplace(dg, cache.dropout);
  dg = activation_backward(Activation::kElu, dg, cache.gaussian_elu);
  Tensor dx = gaussian_0_.backward(dg, cache.gaussian_0, true);
  Tensor ds = score_2_.backward(dscore, cache.score_2, true);
  ds = activation_backward(Activation::kElu, ds, cache.score_elu);
  add_into(dx, score_0_.backward(ds, cache.score_0, true));
  return dx;
}

}  // namespace up::model
