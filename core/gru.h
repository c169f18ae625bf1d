// Multi-layer GRU, batch-first, as torch.nn.GRU(input_size, hidden_size, num_layers,
// batch_first=True) with a zero initial state.
//
//   x  (B, T, I)  ->  y (B, T, H), the last layer's hidden state at every step
//
// Per layer and step (gate order r, z, n, as PyTorch; b_hn sits inside the reset product):
//   r = σ(x W_ir^T + b_ir + h W_hr^T + b_hr)
//   z = σ(x W_iz^T + b_iz + h W_hz^T + b_hz)
//   n = tanh(x W_in^T + b_in + r ⊙ (h W_hn^T + b_hn))
//   h_t = (1 − z) ⊙ n + z ⊙ h_{t-1}                       h_{-1} = 0
// Parameters: <prefix>.weight_ih_l{l} (3H, I_l), .weight_hh_l{l} (3H, H), .bias_ih_l{l} (3H),
// .bias_hh_l{l} (3H); initialised U(-1/sqrt(H), 1/sqrt(H)) as PyTorch.
// Same execution plan as core/lstm.h: one input-projection GEMM for all steps, one recurrent GEMM
// and one fused gate pass per step, one weight-gradient GEMM per matrix, time-major buffers.
#pragma once

#include "core/recurrent_common.h"

#include <string>
#include <vector>

namespace up {

struct GruConfig {
  int64_t input_size = 0;
  int64_t hidden_size = 0;
  int64_t num_layers = 1;
};

struct GruLayerCache {  // time-major; layer l's input is layer l-1's hidden
  Tensor gates;          // (T, B, 3H) activated r, z, n
  Tensor hidden_n;       // (T, B, H)  h_{t-1} W_hn^T + b_hn, the term the reset gate scales
  Tensor hidden;         // (T, B, H)  h_t
};

struct GruCache {
  Tensor input;  // (T, B, I) x, time-major
  std::vector<GruLayerCache> layers;
  // Scratch, reused between calls.
  Tensor step_hidden_proj;  // (B, 3H)    h_{t-1} W_hh^T + b_hh of the current step
  Tensor input_gate_grads;  // (T, B, 3H) dL/d(x W_ih^T + b_ih)
  Tensor hidden_gate_grads; // (T, B, 3H) dL/d(h W_hh^T + b_hh)
  Tensor output_grad;       // (T, B, H)  dL/dh_t from above
  Tensor hidden_carry;      // (B, H)     dL/dh_{t-1} through the recurrence
};

class Gru {
 public:
  Gru() = default;
  Gru(ParameterStore& store, const std::string& prefix, GruConfig config, Rng& rng);

  Tensor forward(const Tensor& x, GruCache* cache) const;
  // dy (B, T, H) -> dx (B, T, I) or empty; same contract as Lstm::backward.
  Tensor backward(const Tensor& dy, GruCache& cache, bool need_input_grad) const;

  const GruConfig& config() const { return config_; }
  int64_t backward_time_steps() const { return backward_time_steps_; }
  // True when some layer is trainable (a backward without input gradient would do work).
  bool backward_needed() const { return lowest_layer_needing_backward(layers_, false) < static_cast<int>(layers_.size()); }

 private:
  using LayerParams = RecurrentLayerParams;  // weight_ih (3H, I_l), weight_hh (3H, H), biases (3H)
  void forward_layer(const LayerParams& p, const Tensor& input, GruLayerCache& layer, GruCache& scratch) const;
  void backward_layer(const LayerParams& p, const Tensor& input, const GruLayerCache& layer,
                      GruCache& scratch, Tensor* input_grad) const;

  std::string name_;
  GruConfig config_;
  std::vector<LayerParams> layers_;
  mutable int64_t backward_time_steps_ = 0;
};

}  // namespace up
