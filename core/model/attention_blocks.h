// GameFormer's attention blocks (GameFormer/predictor_modules.py, ref/gameformer.md §2.1), post-norm.
//
//   FeedForward      Linear(d, F) - GELU - Dropout - Linear(F, d) - Dropout   (<prefix>.0, <prefix>.3)
//   SelfTransformer  h = norm_1(MHA(x, x, x) + x);        y = norm_2(ffn(h) + h)
//   CrossTransformer h = norm_1(MHA(q, kv, kv))  [no residual, quirk 1];  y = norm_2(transformer(h) + h)
//
// Dimensions: R rows (batch, or batch × agent), L queries, S keys, d width.
//   query (R, L, d), key_value (R, S, d), key_padding_mask (R, S) true = ignore  ->  y (R, L, d)
#pragma once

#include "core/model/uniplanner_config.h"
#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/layer_norm.h"
#include "core/nn/linear.h"
#include "core/nn/multihead_attention.h"

#include <string>

namespace up::model {

struct FeedForwardCache {
  LinearCache linear1, linear2;
  ActivationCache gelu;
  DropoutCache dropout1, dropout2;
};

class FeedForward {
 public:
  FeedForward() = default;
  FeedForward(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);
  Tensor forward(const Tensor& x, const DropoutStep& step, FeedForwardCache* cache) const;
  Tensor backward(const Tensor& dy, const FeedForwardCache& cache) const;  // always returns dx

 private:
  Linear linear1_, linear2_;
  Dropout dropout1_, dropout2_;
};

struct SelfTransformerCache {
  MultiheadAttentionCache attention;
  LayerNormCache norm_1, norm_2;
  FeedForwardCache ffn;
};

class SelfTransformer {
 public:
  SelfTransformer() = default;
  SelfTransformer(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);
  Tensor forward(const Tensor& x, const Mask& mask, const DropoutStep& step, SelfTransformerCache* cache) const;
  Tensor backward(const Tensor& dy, const SelfTransformerCache& cache) const;  // -> dx

 private:
  MultiheadAttention self_attention_;
  LayerNorm norm_1_, norm_2_;
  FeedForward ffn_;
};

struct CrossTransformerCache {
  MultiheadAttentionCache attention;
  LayerNormCache norm_1, norm_2;
  FeedForwardCache transformer;
};

struct CrossTransformerGrads {
  Tensor query;      // (R, L, d)
  Tensor key_value;  // (R, S, d), the key and value gradients summed
};

class CrossTransformer {
 public:
  CrossTransformer() = default;
  CrossTransformer(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);
  Tensor forward(const Tensor& query, const Tensor& key_value, const Mask& mask, const DropoutStep& step,
                 CrossTransformerCache* cache) const;
  CrossTransformerGrads backward(const Tensor& dy, const CrossTransformerCache& cache) const;

 private:
  MultiheadAttention cross_attention_;
  FeedForward transformer_;
  LayerNorm norm_1_, norm_2_;
};

// y = a + b element-wise (same shapes); the residual additions of the blocks above.
Tensor add(const Tensor& a, const Tensor& b);
void add_into(Tensor& target, const Tensor& addend);  // target += addend

}  // namespace up::model
