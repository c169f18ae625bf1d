// Multi-head attention, as torch.nn.MultiheadAttention(D, H, dropout, batch_first=True) with
// PyTorch's packed input projection and its state_dict names:
//   <prefix>.in_proj_weight (3D, D)  rows [0, D) project queries, [D, 2D) keys, [2D, 3D) values
//   <prefix>.in_proj_bias   (3D)
//   <prefix>.out_proj.weight (D, D), <prefix>.out_proj.bias (D)
// Initialisation as PyTorch: xavier-uniform in_proj_weight, zero biases, out_proj.weight
// U(-1/sqrt(D), 1/sqrt(D)).
//
// Dimensions: B batch, L query length, S key length, D model width, H heads, E = D / H.
//   query (B, L, D), key (B, S, D), value (B, S, D), key_padding_mask (B, S) or empty
//   q = query Wq^T + bq, k = key Wk^T + bk, v = value Wv^T + bv             (B, L|S, D)
//   per head h (columns [hE, (h+1)E)):  P = softmax(q_h k_h^T / sqrt(E) + mask)  (L, S)
//   context_h = dropout(P) v_h;  y = context Wo^T + bo                        (B, L, D)
// key_padding_mask true = IGNORE that key (PyTorch's convention).
//
// A fully masked batch element (every key ignored) is DEFINED here, where PyTorch gives NaN:
// its attention weights are all zero, so its context is 0 and its output is out_proj.bias; no
// gradient flows through its attention (only out_proj.bias receives its dy). Parity tests
// compare only the rows PyTorch defines.
// Attention-weight dropout uses the counter-based Dropout (core/nn/dropout.h); p = 0 in parity.
// Work is done per (batch element, head): scores, softmax, dropout and context of one (L, S)
// head at a time while it is in cache; dropout(P) is never stored (backward re-applies the mask).
#pragma once

#include "core/nn/dropout.h"
#include "core/nn/linear.h"
#include "core/tensor/mask.h"
#include "core/tensor/parameter_store.h"
#include "core/tensor/random.h"
#include "core/tensor/tensor.h"

#include <string>

namespace up {

struct MultiheadAttentionConfig {
  int64_t embed_dim = 0;  // D
  int64_t num_heads = 1;  // H, must divide D
  float dropout = 0.0f;   // on the attention weights, training only
};

struct MultiheadAttentionCache {
  // Inputs passed as one tensor object are cached once: key empty when it was the query
  // (self-attention), value empty when it was the key (cross-attention to one memory).
  bool key_is_query = false, value_is_key = false;
  Tensor query, key, value;  // (B, L, D), (B, S, D), (B, S, D) the forward inputs
  Tensor q, k, v;            // (B, L, D), (B, S, D), (B, S, D) the projections
  Tensor weights;            // (B, H, L, S) softmax attention weights P (0 at ignored keys)
  DropoutCache dropout;      // dropout(P) is recomputed per head from P and this key
  LinearCache out_proj;      // holds context (B, L, D)
};

struct MultiheadAttentionGrads {
  Tensor query, key, value;  // (B, L, D), (B, S, D), (B, S, D); all empty when not requested
};

class MultiheadAttention {
 public:
  MultiheadAttention() = default;
  MultiheadAttention(ParameterStore& store, const std::string& prefix, MultiheadAttentionConfig config, Rng& rng);

  Tensor forward(const Tensor& query, const Tensor& key, const Tensor& value, const Mask& key_padding_mask,
                 const DropoutStep& step, MultiheadAttentionCache* cache) const;
  // Passing the same tensor object twice (self-attention x, x, x; cross-attention q, m, m)
  // caches it once. dy (B, L, D). Callers sum the gradients of inputs that were one tensor.
  MultiheadAttentionGrads backward(const Tensor& dy, const MultiheadAttentionCache& cache, bool need_input_grad) const;

  const MultiheadAttentionConfig& config() const { return config_; }

 private:
  // rows [part·D, (part+1)·D) of in_proj: 0 = query, 1 = key, 2 = value
  Tensor project(const Tensor& x, int part) const;
  // Accumulates dW_part, db_part; returns d x when need_input_grad.
  Tensor project_backward(const Tensor& d_projected, const Tensor& x, int part, bool need_input_grad) const;
  void check_inputs(const Tensor& query, const Tensor& key, const Tensor& value, const Mask& key_padding_mask) const;

  std::string name_;
  MultiheadAttentionConfig config_;
  ParamRef in_proj_weight_;  // (3D, D)
  ParamRef in_proj_bias_;    // (3D)
  Linear out_proj_;          // (D, D) + (D)
  Dropout dropout_;
};

}  // namespace up
