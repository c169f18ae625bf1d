// Multi-layer LSTM, batch-first, as torch.nn.LSTM(input_size, hidden_size, num_layers,
// batch_first=True) with zero initial states and both bias vectors.
//
//   x  (B, T, I)  ->  y (B, T, H), the last layer's hidden state at every step
//
// Per layer l and step t (gate order i, f, g, o, as PyTorch):
//   a_t = x_t W_ih^T + b_ih + h_{t-1} W_hh^T + b_hh          (B, 4H)
//   i = σ(a_i)  f = σ(a_f)  g = tanh(a_g)  o = σ(a_o)
//   c_t = f ⊙ c_{t-1} + i ⊙ g        h_t = o ⊙ tanh(c_t)      h_{-1} = c_{-1} = 0
// Parameters (state_dict names): <prefix>.weight_ih_l{l} (4H, I_l), .weight_hh_l{l} (4H, H),
// .bias_ih_l{l} (4H), .bias_hh_l{l} (4H); initialised U(-1/sqrt(H), 1/sqrt(H)) as PyTorch.
//
// Speed: the input projections of all T steps are one GEMM; each step does one (B, H)x(H, 4H)
// GEMM and one fused pass over the gates; the weight gradients of all steps are one GEMM each.
// Step 0 skips the recurrent GEMMs (h_{-1} = 0). Buffers are time-major (core/recurrent_layout.h)
// and live in the cache, so a training loop that reuses its cache allocates nothing per step.
#pragma once

#include "core/recurrent_common.h"

#include <string>
#include <vector>

namespace up {

struct LstmConfig {
  int64_t input_size = 0;
  int64_t hidden_size = 0;
  int64_t num_layers = 1;
};

struct LstmLayerCache {  // every buffer time-major; layer l's input is layer l-1's hidden
  Tensor gates;      // (T, B, 4H)  activated gates i, f, g, o
  Tensor cell;       // (T, B, H)   c_t
  Tensor cell_tanh;  // (T, B, H)   tanh(c_t)
  Tensor hidden;     // (T, B, H)   h_t
};

struct LstmCache {
  Tensor input;  // (T, B, I) x, time-major
  std::vector<LstmLayerCache> layers;
  // Backward scratch, reused between calls.
  Tensor gate_grads;   // (T, B, 4H) dL/da_t of the layer being back-propagated
  Tensor output_grad;  // (T, B, H)  dL/dh_t from above (time-major)
  Tensor hidden_carry; // (B, H)     dL/dh_{t-1} through the recurrence
  Tensor cell_carry;   // (B, H)     dL/dc_{t-1}
};

class Lstm {
 public:
  Lstm() = default;
  Lstm(ParameterStore& store, const std::string& prefix, LstmConfig config, Rng& rng);

  // cache may be null for inference.
  Tensor forward(const Tensor& x, LstmCache* cache) const;
  // dy (B, T, H) -> dx (B, T, I), or an empty tensor when need_input_grad is false. Accumulates
  // the parameter gradients of trainable layers; does nothing at all when no layer is trainable
  // and no input gradient is wanted. The cache's scratch buffers are reused.
  Tensor backward(const Tensor& dy, LstmCache& cache, bool need_input_grad) const;

  const LstmConfig& config() const { return config_; }
  // Time steps back-propagated since construction (a frozen, input-grad-free LSTM adds none).
  int64_t backward_time_steps() const { return backward_time_steps_; }
  // True when some layer is trainable (a backward without input gradient would do work).
  bool backward_needed() const { return lowest_layer_needing_backward(layers_, false) < static_cast<int>(layers_.size()); }

 private:
  using LayerParams = RecurrentLayerParams;  // weight_ih (4H, I_l), weight_hh (4H, H), biases (4H)
  // input (T, B, I_l) -> layer's buffers.
  void forward_layer(const LayerParams& p, const Tensor& input, LstmLayerCache& layer) const;
  // scratch.output_grad (T, B, H) -> *input_grad (T, B, I_l) when input_grad is not null.
  void backward_layer(const LayerParams& p, const Tensor& input, const LstmLayerCache& layer,
                      LstmCache& scratch, Tensor* input_grad) const;

  std::string name_;
  LstmConfig config_;
  std::vector<LayerParams> layers_;
  mutable int64_t backward_time_steps_ = 0;
};

}  // namespace up
