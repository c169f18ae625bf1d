#include "core/model/attention_blocks.h"

#include <stdexcept>

namespace up::model {

Tensor add(const Tensor& a, const Tensor& b) {
  Tensor y = a;
  add_into(y, b);
  return y;
}

void add_into(Tensor& target, const Tensor& addend) {
  if (target.shape() != addend.shape())
    throw std::invalid_argument("add: shapes " + shape_string(target.shape()) + " and " + shape_string(addend.shape()) +
                                " differ");
  target.vector() += addend.vector();
}

// ---------------------------------------------------------------------------------------------
FeedForward::FeedForward(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng)
    : linear1_(store, prefix + ".0", {.in_features = config.d, .out_features = config.ffn}, rng),
      linear2_(store, prefix + ".3", {.in_features = config.ffn, .out_features = config.d}, rng),
      dropout1_(prefix + ".2", {.p = config.dropout}),
      dropout2_(prefix + ".4", {.p = config.dropout}) {}

Tensor FeedForward::forward(const Tensor& x, const DropoutStep& step, FeedForwardCache* cache) const {
  Tensor h = linear1_.forward(x, cache ? &cache->linear1 : nullptr);  // (.., F)
  h = activation_forward(Activation::kGelu, std::move(h), cache ? &cache->gelu : nullptr);
  dropout1_.forward_inplace(h, step, cache ? &cache->dropout1 : nullptr);
  Tensor y = linear2_.forward(std::move(h), cache ? &cache->linear2 : nullptr);  // (.., d)
  dropout2_.forward_inplace(y, step, cache ? &cache->dropout2 : nullptr);
  return y;
}

Tensor FeedForward::backward(const Tensor& dy, const FeedForwardCache& cache) const {
  Tensor d = dropout2_.backward(dy, cache.dropout2);
  d = linear2_.backward(d, cache.linear2, true);
  dropout1_.backward_inplace(d, cache.dropout1);
  d = activation_backward(Activation::kGelu, d, cache.gelu);
  return linear1_.backward(d, cache.linear1, true);
}

// ---------------------------------------------------------------------------------------------
SelfTransformer::SelfTransformer(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config,
                                 Rng& rng)
    : self_attention_(store, prefix + ".self_attention",
                      {.embed_dim = config.d, .num_heads = config.heads, .dropout = config.dropout}, rng),
      norm_1_(store, prefix + ".norm_1", {.features = config.d}),
      norm_2_(store, prefix + ".norm_2", {.features = config.d}),
      ffn_(store, prefix + ".ffn", config, rng) {}

Tensor SelfTransformer::forward(const Tensor& x, const Mask& mask, const DropoutStep& step,
                                SelfTransformerCache* cache) const {
  Tensor a = self_attention_.forward(x, x, x, mask, step, cache ? &cache->attention : nullptr);
  add_into(a, x);
  Tensor h = norm_1_.forward(a, cache ? &cache->norm_1 : nullptr);  // h = norm_1(a + x)
  Tensor f = ffn_.forward(h, step, cache ? &cache->ffn : nullptr);
  add_into(f, h);
  return norm_2_.forward(f, cache ? &cache->norm_2 : nullptr);  // y = norm_2(f + h)
}

Tensor SelfTransformer::backward(const Tensor& dy, const SelfTransformerCache& cache) const {
  Tensor dsum = norm_2_.backward(dy, cache.norm_2, true);
  Tensor dh = add(dsum, ffn_.backward(dsum, cache.ffn));
  Tensor da = norm_1_.backward(dh, cache.norm_1, true);
  MultiheadAttentionGrads g = self_attention_.backward(da, cache.attention, true);
  Tensor dx = da;  // the residual
  add_into(dx, g.query);
  add_into(dx, g.key);
  add_into(dx, g.value);
  return dx;
}

// ---------------------------------------------------------------------------------------------
CrossTransformer::CrossTransformer(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config,
                                   Rng& rng)
    : cross_attention_(store, prefix + ".cross_attention",
                       {.embed_dim = config.d, .num_heads = config.heads, .dropout = config.dropout}, rng),
      transformer_(store, prefix + ".transformer", config, rng),
      norm_1_(store, prefix + ".norm_1", {.features = config.d}),
      norm_2_(store, prefix + ".norm_2", {.features = config.d}) {}

Tensor CrossTransformer::forward(const Tensor& query, const Tensor& key_value, const Mask& mask,
                                 const DropoutStep& step, CrossTransformerCache* cache) const {
  Tensor a = cross_attention_.forward(query, key_value, key_value, mask, step, cache ? &cache->attention : nullptr);
  Tensor h = norm_1_.forward(a, cache ? &cache->norm_1 : nullptr);
  Tensor f = transformer_.forward(h, step, cache ? &cache->transformer : nullptr);
  add_into(f, h);
  return norm_2_.forward(f, cache ? &cache->norm_2 : nullptr);  // y = norm_2(f + h)
}

CrossTransformerGrads CrossTransformer::backward(const Tensor& dy, const CrossTransformerCache& cache) const {
  Tensor dsum = norm_2_.backward(dy, cache.norm_2, true);
  Tensor dh = add(dsum, transformer_.backward(dsum, cache.transformer));
  Tensor da = norm_1_.backward(dh, cache.norm_1, true);
  MultiheadAttentionGrads g = cross_attention_.backward(da, cache.attention, true);
  add_into(g.key, g.value);
  return {std::move(g.query), std::move(g.key)};
}

}  // namespace up::model
