#include "core/model/neural_planner.h"

#include "core/tensor/tensor_ops.h"

namespace up::model {

NeuralPlanner::NeuralPlanner(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : config_(config),
      route_encoder_(store, prefix + ".route_encoder", 3, config.route_points, config, rng),
      route_fusion_(store, prefix + ".route_fusion", config, rng),
      decoder_0_(store, prefix + ".plan_decoder.0", {.in_features = 2 * config.d, .out_features = config.d}, rng),
      decoder_3_(store, prefix + ".plan_decoder.3", {.in_features = config.d, .out_features = config.future * 2}, rng),
      dropout_(prefix + ".plan_decoder.2", {.p = config.dropout}) {}

Tensor NeuralPlanner::forward(const Tensor& env_encoding, const Tensor& route_lanes, const Tensor& initial_state,
                              const Tensor& guide, const DropoutStep& step, NeuralPlannerCache* cache) const {
  const int64_t B = env_encoding.dim(0), d = config_.d;
  check_shape(env_encoding, {B, config_.modes, d}, "planner", "env_encoding");
  check_shape(route_lanes, {B, config_.route_lanes, config_.route_points, 3}, "planner", "route_lanes");
  const bool keep = cache != nullptr;
  MapTokens route = route_encoder_.forward(route_lanes, step, keep ? &cache->route_encoder : nullptr);
  const int64_t R = route.tokens.dim(1);
  for (int64_t b = 0; b < B; ++b) route.mask.set(b * R, false);  // at least one valid key
  Tensor route_encoding = route_fusion_.forward(env_encoding, route.tokens, route.mask, step,
                                                keep ? &cache->route_fusion : nullptr);  // (B, M, d)
  Tensor pooled = max_pool_forward(concat({&env_encoding, &route_encoding}, 2), 1, Mask(),
                                   keep ? &cache->mode_max : nullptr);  // (B, 2d)
  if (!guide.empty()) {
    check_shape(guide, {B, 2 * d}, "planner", "guide");
    add_into(pooled, guide);
  }
  Tensor h = decoder_0_.forward(pooled, keep ? &cache->decoder_0 : nullptr);
  h = activation_forward(Activation::kElu, std::move(h), keep ? &cache->elu : nullptr);
  dropout_.forward_inplace(h, step, keep ? &cache->dropout : nullptr);
  Tensor control =
      decoder_3_.forward(std::move(h), keep ? &cache->decoder_3 : nullptr).reshaped({B, config_.future, 2});
  return rollout_forward(control, initial_state, keep ? &cache->rollout : nullptr);
}

NeuralPlannerGrads NeuralPlanner::backward(const Tensor& dplan, const NeuralPlannerCache& cache, bool need_env_grad,
                                           bool need_guide_grad) const {
  const int64_t d = config_.d;
  Tensor dcontrol = rollout_backward(dplan, cache.rollout);
  Tensor dh = decoder_3_.backward(dcontrol.reshaped({-1, config_.future * 2}), cache.decoder_3, true);
  dropout_.backward_inplace(dh, cache.dropout);
  dh = activation_backward(Activation::kElu, dh, cache.elu);
  const bool need_pooled = need_env_grad || need_guide_grad;
  Tensor dpooled = decoder_0_.backward(dh, cache.decoder_0, need_pooled);  // (B, 2d)
  NeuralPlannerGrads grads;
  if (need_guide_grad) grads.guide = dpooled;
  if (!need_env_grad) return grads;
  std::vector<Tensor> dparts = concat_backward(max_pool_backward(dpooled, cache.mode_max), {d, d}, 2);
  CrossTransformerGrads g = route_fusion_.backward(dparts[1], cache.route_fusion);
  route_encoder_.backward(g.key_value, cache.route_encoder);
  grads.env_encoding = std::move(dparts[0]);
  add_into(grads.env_encoding, g.query);
  return grads;
}

}  // namespace up::model
