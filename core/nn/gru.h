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
// Same execution plan as core/nn/lstm.h: per step the input projection, one recurrent GEMM and one
// fused gate pass on that step's block; one dW_hh GEMM, dW_ih and bias sums per step; time-major
// buffers.
#pragma once

#include "core/nn/recurrent_layer.h"

#include <string>
#include <vector>

namespace up {

using GruConfig = RecurrentConfig;

struct GruLayerCache {  // time-major; layer l's input is layer l-1's hidden
  Tensor gates;         // (T, B, 3H) activated r, z, n
  Tensor hidden_n;      // (T, B, H)  h_{t-1} W_hn^T + b_hn, the term the reset gate scales
  Tensor hidden;        // (T, B, H)  h_t
};

struct GruCache {
  Tensor input;  // (T, B, I) x, time-major
  std::vector<GruLayerCache> layers;
  // Scratch, reused between calls.
  Tensor step_hidden_proj;   // (B, 3H)    h_{t-1} W_hh^T + b_hh of the current step
  Tensor input_gate_grads;   // (T, B, 3H) dL/d(x W_ih^T + b_ih)
  Tensor hidden_gate_grads;  // (T, B, 3H) dL/d(h W_hh^T + b_hh)
  Tensor output_grad;        // (T, B, H)  dy, time-major (the batch-first entry point)
  Tensor between_layers[2];  // (T, B, H)  dL/dh of the layer below, ping-pong
  Tensor hidden_carry;       // (B, H)     dL/dh_{t-1} through the recurrence
};

class Gru : public RecurrentLayer<Gru, GruCache> {
 public:
  Gru() = default;
  Gru(ParameterStore& store, const std::string& prefix, GruConfig config, Rng& rng);
  // forward, backward, forward_time_major, backward_time_major: core/nn/recurrent_layer.h

 private:
  friend class RecurrentLayer<Gru, GruCache>;
  // input (T, B, I_l) -> the layer's buffers. weight_ih (3H, I_l), weight_hh (3H, H), biases (3H).
  void forward_layer(const RecurrentLayerParams& p, const Tensor& input, GruLayerCache& layer, GruCache& scratch) const;
  void backward_layer(const RecurrentLayerParams& p, const Tensor& input, const GruLayerCache& layer,
                      const Tensor& output_grad, GruCache& scratch, Tensor* input_grad) const;
};

}  // namespace up
