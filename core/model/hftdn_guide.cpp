#include "core/model/hftdn_guide.h"

#include "core/model/scene_encoder.h"

namespace up::model {

HftdnGuide::HftdnGuide(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : config_(config),
      udtgm_(store, prefix + ".udtgm", {.input_size = 3, .hidden_size = config.d, .num_layers = 1}, rng),
      cross_attention_(store, prefix + ".cross_attention", {.embed_dim = config.d, .num_heads = config.heads}, rng),
      injection_(store, prefix + ".injection", {.in_features = config.d, .out_features = 2 * config.d}, rng) {
  injection_.weight().value_vector().setZero();
  injection_.bias().value_vector().setZero();
}

Tensor HftdnGuide::forward(const Tensor& candidates, const Tensor& env_encoding, const DropoutStep& step,
                           HftdnGuideCache* cache) const {
  const int64_t K = config_.candidates, F = config_.future, d = config_.d, n = config_.groups;
  check_shape(candidates, {-1, K, F, 3}, "hftdn", "candidates");
  const int64_t B = candidates.dim(0);
  const bool keep = cache != nullptr;
  Tensor encoded = last_step(udtgm_.forward(candidates.reshaped({B * K, F, 3}), keep ? &cache->udtgm : nullptr));
  // (B·K, d) viewed as (B, n, K/n, d): mean over a group's members, then max over the groups
  Tensor group_means = mean_pool_forward(std::move(encoded).reshaped({B, n, K / n, d}), 2, Mask(),
                                         keep ? &cache->group_mean : nullptr);                  // (B, n, d)
  Tensor query = max_pool_forward(group_means, 1, Mask(), keep ? &cache->group_max : nullptr);  // (B, d)
  Tensor guide = cross_attention_.forward(query.reshaped({B, 1, d}), env_encoding, env_encoding, Mask(), step,
                                          keep ? &cache->cross_attention : nullptr);  // (B, 1, d)
  if (keep) cache->candidate_shape = candidates.shape();
  return injection_.forward(std::move(guide).reshaped({B, d}), keep ? &cache->injection : nullptr);
}

void HftdnGuide::backward(const Tensor& dguide, HftdnGuideCache& cache) const {
  const int64_t B = cache.candidate_shape[0], K = config_.candidates, F = config_.future, d = config_.d;
  Tensor dr = injection_.backward(dguide, cache.injection, true);
  MultiheadAttentionGrads g = cross_attention_.backward(dr.reshaped({B, 1, d}), cache.cross_attention, true);
  Tensor dmeans = max_pool_backward(g.query.reshaped({B, d}), cache.group_max);
  Tensor dencoded = mean_pool_backward(dmeans, cache.group_mean).reshaped({B * K, d});
  udtgm_.backward(last_step_backward(dencoded, {B * K, F, d}), cache.udtgm, false);
}

}  // namespace up::model
