#include "core/nn/transformer_encoder_layer.h"

namespace up {

namespace {

void add_into(Tensor& total, const Tensor& part) { total.vector() += part.vector(); }

}  // namespace

TransformerEncoderLayer::TransformerEncoderLayer(ParameterStore& store, const std::string& prefix,
                                                 TransformerEncoderLayerConfig config, Rng& rng)
    : name_(prefix), store_(&store), config_(config) {
  const int64_t d = config.d_model, f = config.dim_feedforward;
  self_attn_ = MultiheadAttention(store, prefix + ".self_attn",
                                  {.embed_dim = d, .num_heads = config.num_heads, .dropout = config.dropout}, rng);
  linear1_ = Linear(store, prefix + ".linear1", {.in_features = d, .out_features = f}, rng);
  linear2_ = Linear(store, prefix + ".linear2", {.in_features = f, .out_features = d}, rng);
  norm1_ = LayerNorm(store, prefix + ".norm1", {.features = d, .eps = config.layer_norm_eps});
  norm2_ = LayerNorm(store, prefix + ".norm2", {.features = d, .eps = config.layer_norm_eps});
  dropout1_ = Dropout(prefix + ".dropout1", {.p = config.dropout});
  dropout_ = Dropout(prefix + ".dropout", {.p = config.dropout});
  dropout2_ = Dropout(prefix + ".dropout2", {.p = config.dropout});
}

Tensor TransformerEncoderLayer::forward(const Tensor& x, const Mask& key_padding_mask, const DropoutStep& step,
                                        TransformerEncoderLayerCache* cache) const {
  check_shape(x, {-1, -1, config_.d_model}, name_, "x");
  TransformerEncoderLayerCache local;
  TransformerEncoderLayerCache& c = cache ? *cache : local;
  // a = x + dropout1(self_attn(x)); x1 = norm1(a)
  Tensor a = self_attn_.forward(x, x, x, key_padding_mask, step, &c.self_attn);
  dropout1_.forward_inplace(a, step, &c.dropout1);
  add_into(a, x);
  Tensor x1 = norm1_.forward(a, &c.norm1);
  // f = linear2(dropout(gelu(linear1(x1)))); y = norm2(x1 + dropout2(f))
  Tensor hidden = activation_forward(Activation::kGelu, linear1_.forward(x1, &c.linear1), &c.activation);
  dropout_.forward_inplace(hidden, step, &c.dropout);
  Tensor s = linear2_.forward(hidden, nullptr);  // backward recomputes hidden (one GELU pass)
  dropout2_.forward_inplace(s, step, &c.dropout2);
  add_into(s, x1);
  return norm2_.forward(s, &c.norm2);
}

Tensor TransformerEncoderLayer::backward(const Tensor& dy, const TransformerEncoderLayerCache& c,
                                         bool need_input_grad) const {
  if (!need_input_grad && !store_->any_trainable(name_)) return Tensor();
  // y = norm2(s), s = x1 + dropout2(f)
  Tensor ds = norm2_.backward(dy, c.norm2, true);
  Tensor df = ds;
  dropout2_.backward_inplace(df, c.dropout2);
  // linear2's input hidden = dropout(gelu(pre)), recomputed from the cached GELU input
  LinearCache linear2_input{.input = activation_forward(Activation::kGelu, c.activation.saved, nullptr)};
  dropout_.apply_to_range(linear2_input.input.data(), 0, linear2_input.input.numel(), c.dropout);
  Tensor d_hidden = linear2_.backward(df, linear2_input, true);
  dropout_.backward_inplace(d_hidden, c.dropout);
  Tensor dx1 = linear1_.backward(activation_backward(Activation::kGelu, d_hidden, c.activation), c.linear1, true);
  add_into(dx1, ds);
  // x1 = norm1(a), a = x + dropout1(self_attn(x, x, x))
  Tensor da = norm1_.backward(dx1, c.norm1, true);
  Tensor d_attention = da;
  dropout1_.backward_inplace(d_attention, c.dropout1);
  MultiheadAttentionGrads attn = self_attn_.backward(d_attention, c.self_attn, need_input_grad);
  if (!need_input_grad) return Tensor();
  add_into(da, attn.query);
  add_into(da, attn.key);
  add_into(da, attn.value);
  return da;
}

}  // namespace up
