#include "core/model/scene_encoder.h"

#include "core/tensor/tensor_ops.h"

#include <cstring>

namespace up::model {

Tensor last_step(const Tensor& x) {
  const int64_t B = x.dim(0), T = x.dim(1), D = x.dim(2);
  Tensor y({B, D});
  for (int64_t b = 0; b < B; ++b) std::memcpy(y.data() + b * D, x.data() + (b * T + T - 1) * D, sizeof(float) * D);
  return y;
}

Tensor last_step_backward(const Tensor& dy, const Shape& x_shape) {
  const int64_t B = x_shape[0], T = x_shape[1], D = x_shape[2];
  Tensor dx(x_shape);
  for (int64_t b = 0; b < B; ++b) std::memcpy(dx.data() + (b * T + T - 1) * D, dy.data() + b * D, sizeof(float) * D);
  return dx;
}

SceneEncoder::SceneEncoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : config_(config),
      ego_encoder_(store, prefix + ".ego_encoder.motion", {.input_size = 7, .hidden_size = config.d, .num_layers = 2},
                   rng),
      agent_encoder_(store, prefix + ".agent_encoder.motion",
                     {.input_size = 11, .hidden_size = config.d, .num_layers = 2}, rng),
      lane_encoder_(store, prefix + ".lane_encoder", 7, config.lane_points, config, rng),
      crosswalk_encoder_(store, prefix + ".crosswalk_encoder", 3, config.crosswalk_points, config, rng) {
  for (int64_t i = 0; i < config.encoder_layers; ++i)
    layers_.emplace_back(
        store, prefix + ".fusion_encoder.layers." + std::to_string(i),
        TransformerEncoderLayerConfig{
            .d_model = config.d, .num_heads = config.heads, .dim_feedforward = config.ffn, .dropout = config.dropout},
        rng);
  if (config.use_gftm)
    prior_projection_ =
        Linear(store, prefix + ".prior_projection", {.in_features = config.d, .out_features = config.d}, rng);
}

SceneEncoding SceneEncoder::forward(const SceneEncoderInputs& in, const Tensor& prior, const DropoutStep& step,
                                    SceneEncoderCache* cache) const {
  const UniPlannerConfig& c = config_;
  check_shape(*in.ego_agent_past, {-1, c.history, 7}, "encoder", "ego_agent_past");
  const int64_t B = in.ego_agent_past->dim(0), A = c.agents(), H = c.history, d = c.d;
  check_shape(*in.neighbor_agents_past, {B, A - 1, H, 11}, "encoder", "neighbor_agents_past");
  check_shape(*in.lanes, {B, c.lanes, c.lane_points, 7}, "encoder", "lanes");
  check_shape(*in.crosswalks, {B, c.crosswalks, c.crosswalk_points, 3}, "encoder", "crosswalks");
  const bool keep = cache != nullptr;

  // Actors' current states (B, A, 5) and their mask.
  SceneEncoding out;
  out.current_states = Tensor({B, A, 5});
  for (int64_t b = 0; b < B; ++b)
    for (int64_t a = 0; a < A; ++a) {
      const float* row = a == 0 ? in.ego_agent_past->data() + (b * H + H - 1) * 7
                                : in.neighbor_agents_past->data() + ((b * (A - 1) + a - 1) * H + H - 1) * 11;
      std::memcpy(out.current_states.data() + (b * A + a) * 5, row, sizeof(float) * 5);
    }

  Tensor ego = last_step(ego_encoder_.forward(*in.ego_agent_past, keep ? &cache->ego : nullptr));  // (B, d)
  Tensor neighbors = last_step(agent_encoder_.forward(in.neighbor_agents_past->reshaped({B * (A - 1), H, 11}),
                                                      keep ? &cache->agents : nullptr));  // (B·(A-1), d)
  MapTokens lanes = lane_encoder_.forward(*in.lanes, step, keep ? &cache->lanes : nullptr);
  MapTokens crosswalks = crosswalk_encoder_.forward(*in.crosswalks, step, keep ? &cache->crosswalks : nullptr);
  const Tensor ego_token = std::move(ego).reshaped({B, 1, d});
  const Tensor neighbor_tokens = std::move(neighbors).reshaped({B, A - 1, d});
  std::vector<const Tensor*> parts = {&ego_token, &neighbor_tokens, &lanes.tokens, &crosswalks.tokens};
  Tensor prior_token;
  const bool with_prior = c.use_gftm;
  if (with_prior) {
    check_shape(prior, {B, d}, "encoder", "prior");
    prior_token = prior_projection_.forward(prior, keep ? &cache->prior_projection : nullptr).reshaped({B, 1, d});
    parts.push_back(&prior_token);
  }
  Tensor tokens = concat(parts, 1);  // (B, S, d)
  const int64_t S = tokens.dim(1);
  const int64_t Tl = lanes.tokens.dim(1), Tc = crosswalks.tokens.dim(1);

  out.mask = Mask({B, S});
  for (int64_t b = 0; b < B; ++b) {
    for (int64_t a = 0; a < A; ++a) {
      const float* s = out.current_states.data() + (b * A + a) * 5;
      out.mask.set(b * S + a, s[0] + s[1] + s[2] + s[3] + s[4] == 0.0f);
    }
    for (int64_t t = 0; t < Tl; ++t) out.mask.set(b * S + A + t, lanes.mask.ignored(b * Tl + t));
    for (int64_t t = 0; t < Tc; ++t) out.mask.set(b * S + A + Tl + t, crosswalks.mask.ignored(b * Tc + t));
  }

  if (keep) {
    cache->layers.resize(layers_.size());
    cache->ego_shape = in.ego_agent_past->shape();
    cache->neighbor_shape = in.neighbor_agents_past->shape();
    cache->lane_tokens = Tl;
    cache->crosswalk_tokens = Tc;
  }
  for (size_t i = 0; i < layers_.size(); ++i)
    tokens = layers_[i].forward(tokens, out.mask, step, keep ? &cache->layers[i] : nullptr);
  out.encoding = std::move(tokens);
  return out;
}

Tensor SceneEncoder::backward(const Tensor& dencoding, SceneEncoderCache& cache) const {
  const int64_t B = cache.ego_shape[0], H = cache.ego_shape[1], A = config_.agents(), d = config_.d;
  Tensor dtokens = dencoding;
  for (size_t i = layers_.size(); i-- > 0;) dtokens = layers_[i].backward(dtokens, cache.layers[i], true);
  std::vector<int64_t> extents = {1, A - 1, cache.lane_tokens, cache.crosswalk_tokens};
  if (config_.use_gftm) extents.push_back(1);
  std::vector<Tensor> d_parts = concat_backward(dtokens, extents, 1);
  Tensor dprior;
  if (config_.use_gftm) dprior = prior_projection_.backward(d_parts[4].reshaped({B, d}), cache.prior_projection, true);
  crosswalk_encoder_.backward(d_parts[3], cache.crosswalks);
  lane_encoder_.backward(d_parts[2], cache.lanes);
  agent_encoder_.backward(last_step_backward(d_parts[1].reshaped({B * (A - 1), d}), {B * (A - 1), H, d}), cache.agents,
                          false);
  ego_encoder_.backward(last_step_backward(d_parts[0].reshaped({B, d}), {B, H, d}), cache.ego, false);
  return dprior;
}

}  // namespace up::model
