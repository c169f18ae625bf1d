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
// Speed: each step computes its input projection, one (B, H)x(H, 4H) recurrent GEMM and one fused
// pass over the gates on its own (B, 4H) block, which stays in cache. Backward: dW_hh of all steps
// is one GEMM; dW_ih and the bias sums accumulate per step while its gate gradients are in cache.
// Step 0 skips the recurrent GEMMs (h_{-1} = 0). Buffers are time-major (core/nn/recurrent_parameters.h)
// and live in the cache, so a training loop that reuses its cache allocates nothing per step.
#pragma once

#include "core/nn/recurrent_layer.h"

#include <string>
#include <vector>

namespace up {

using LstmConfig = RecurrentConfig;

struct LstmLayerCache {  // every buffer time-major; layer l's input is layer l-1's hidden
  Tensor gates;          // (T, B, 4H)  activated gates i, f, g, o
  Tensor cell;           // (T, B, H)   c_t
  Tensor cell_tanh;      // (T, B, H)   tanh(c_t)
  Tensor hidden;         // (T, B, H)   h_t
};

struct LstmCache {
  Tensor input;  // (T, B, I) x, time-major
  std::vector<LstmLayerCache> layers;
  // Backward scratch, reused between calls.
  Tensor gate_grads;         // (T, B, 4H)  dL/da_t of the layer being back-propagated
  Tensor output_grad;        // (T, B, H)   dy, time-major (the batch-first entry point)
  Tensor between_layers[2];  // (T, B, H)   dL/dh of the layer below, ping-pong
  Tensor hidden_carry;       // (B, H)      dL/dh_{t-1} through the recurrence
  Tensor cell_carry;         // (B, H)      dL/dc_{t-1}
};

class Lstm : public RecurrentLayer<Lstm, LstmCache> {
 public:
  Lstm() = default;
  Lstm(ParameterStore& store, const std::string& prefix, LstmConfig config, Rng& rng);
  // forward, backward, forward_time_major, backward_time_major: core/nn/recurrent_layer.h

 private:
  friend class RecurrentLayer<Lstm, LstmCache>;
  // input (T, B, I_l) -> the layer's buffers. weight_ih (4H, I_l), weight_hh (4H, H), biases (4H).
  void forward_layer(const RecurrentLayerParams& p, const Tensor& input, LstmLayerCache& layer,
                     LstmCache& scratch) const;
  // output_grad (T, B, H) -> *input_grad (T, B, I_l) when input_grad is not null.
  void backward_layer(const RecurrentLayerParams& p, const Tensor& input, const LstmLayerCache& layer,
                      const Tensor& output_grad, LstmCache& scratch, Tensor* input_grad) const;
};

}  // namespace up
