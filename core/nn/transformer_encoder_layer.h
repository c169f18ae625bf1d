// One Transformer encoder layer, as torch.nn.TransformerEncoderLayer(D, H, F, dropout,
// activation="gelu", batch_first=True, norm_first=False) — post-norm — with its state_dict names
// (self_attn.*, linear1.*, linear2.*, norm1.*, norm2.*, declared in PyTorch's order).
//
// Dimensions: B batch, T tokens, D model width, F feed-forward width.
//   x (B, T, D), key_padding_mask (B, T) (true = ignore) or empty
//   a  = x + dropout1(self_attn(x, x, x, mask))
//   x1 = norm1(a)
//   f  = linear2(dropout(gelu(linear1(x1))))                 (B, T, F) inside
//   y  = norm2(x1 + dropout2(f))                             (B, T, D)
// A fully masked batch element is defined by the attention's rule (core/nn/multihead_attention.h).
#pragma once

#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/layer_norm.h"
#include "core/nn/linear.h"
#include "core/nn/multihead_attention.h"
#include "core/tensor/mask.h"

#include <string>

namespace up {

struct TransformerEncoderLayerConfig {
  int64_t d_model = 0;          // D
  int64_t num_heads = 1;        // H
  int64_t dim_feedforward = 0;  // F
  float dropout = 0.0f;         // attention weights, dropout, dropout1, dropout2
  float layer_norm_eps = 1e-5f;
};

struct TransformerEncoderLayerCache {
  MultiheadAttentionCache self_attn;
  DropoutCache dropout1, dropout, dropout2;
  LayerNormCache norm1, norm2;
  LinearCache linear1;         // linear2's input dropout(gelu(·)) is not cached: backward
  ActivationCache activation;  // recomputes it from the GELU input (B, T, F) kept here
};

class TransformerEncoderLayer {
 public:
  TransformerEncoderLayer() = default;
  TransformerEncoderLayer(ParameterStore& store, const std::string& prefix, TransformerEncoderLayerConfig config,
                          Rng& rng);

  Tensor forward(const Tensor& x, const Mask& key_padding_mask, const DropoutStep& step,
                 TransformerEncoderLayerCache* cache) const;
  // dy (B, T, D) -> dx (B, T, D), or an empty tensor when need_input_grad is false. A frozen
  // layer asked for no input gradient returns at once, without any backward work.
  Tensor backward(const Tensor& dy, const TransformerEncoderLayerCache& cache, bool need_input_grad) const;

  const TransformerEncoderLayerConfig& config() const { return config_; }

 private:
  std::string name_;
  const ParameterStore* store_ = nullptr;
  TransformerEncoderLayerConfig config_;
  MultiheadAttention self_attn_;
  Linear linear1_, linear2_;
  LayerNorm norm1_, norm2_;
  Dropout dropout1_, dropout_, dropout2_;
};

}  // namespace up
