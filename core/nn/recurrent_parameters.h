// What the recurrent layers (core/nn/lstm.h, core/nn/gru.h) share: their parameter set per layer and
// its PyTorch names, and the time-major layout helpers.
//
// The public API of a recurrent layer is batch-first, as torch.nn with batch_first=True:
//   x (B, T, F).
// Inside, a layer works time-major, (T, B, F): the B rows of one time step are then one contiguous
// (B, F) matrix, so the per-step recurrent GEMM and the whole-sequence weight-gradient GEMMs run on
// plain contiguous blocks with no strided gathers.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/random.h"
#include "core/tensor/tensor.h"

#include <string>
#include <vector>

namespace up {

// One layer's parameters; G = gates per step (4 for an LSTM, 3 for a GRU).
struct RecurrentLayerParams {
  ParamRef weight_ih;  // (G*H, I_l)
  ParamRef weight_hh;  // (G*H, H)
  ParamRef bias_ih;    // (G*H)
  ParamRef bias_hh;    // (G*H)
  bool any_trainable() const;
};

// Declares <prefix>.weight_ih_l{l}, weight_hh_l{l}, bias_ih_l{l}, bias_hh_l{l} for every layer, in
// PyTorch's order, initialised U(-1/sqrt(H), 1/sqrt(H)).
std::vector<RecurrentLayerParams> declare_recurrent_layers(ParameterStore& store, const std::string& prefix,
                                                           int64_t input_size, int64_t hidden_size, int64_t num_layers,
                                                           int64_t gates, Rng& rng);

// The lowest layer a backward pass must reach: 0 when the input gradient is wanted, else the
// lowest trainable layer; layers.size() when nothing needs a backward pass at all.
int lowest_layer_needing_backward(const std::vector<RecurrentLayerParams>& layers, bool need_input_grad);

// The multi-layer backward both layers share: from the top layer down to the lowest one that
// needs it, calls backward_layer(l, output_grad (T, B, H), input_grad or null) where input_grad
// (T, B, I_l) is one of the two ping-pong buffers and becomes layer l-1's output_grad. Returns
// the input gradient of layer 0 (time-major) when need_input_grad, else null.
template <typename BackwardLayer>
const Tensor* backward_through_layers(const std::vector<RecurrentLayerParams>& layers, const Tensor& top_output_grad,
                                      bool need_input_grad, Tensor (&between_layers)[2],
                                      BackwardLayer&& backward_layer) {
  const int lowest = lowest_layer_needing_backward(layers, need_input_grad);
  const Tensor* output_grad = &top_output_grad;
  for (int l = static_cast<int>(layers.size()) - 1; l >= lowest; --l) {
    Tensor* input_grad = (l > lowest || need_input_grad) ? &between_layers[l % 2] : nullptr;
    backward_layer(static_cast<size_t>(l), *output_grad, input_grad);
    output_grad = input_grad;
  }
  return need_input_grad ? output_grad : nullptr;
}

// (A, B, F) -> (B, A, F): batch-first <-> time-major. Throws unless the tensor has rank 3.
Tensor swap_leading_axes(const Tensor& x, std::string_view where);
// The same into `out`, reusing its buffer when the shape already matches.
void swap_leading_axes_into(const Tensor& x, Tensor& out, std::string_view where);

// The (rows, cols) row-major block of `t` that starts at row `first_row` (t viewed as a matrix).
// Used for "time steps a..b" of a time-major (T, B, F) buffer: first_row = a * B.
MatrixMap row_block(Tensor& t, int64_t first_row, int64_t rows);
ConstMatrixMap row_block(const Tensor& t, int64_t first_row, int64_t rows);

// Gives `t` the shape `shape`, keeping its buffer when the shape already matches (the contents are
// then stale: callers overwrite every element). Lets caches be reused across training steps.
void reuse_or_allocate(Tensor& t, const Shape& shape);

}  // namespace up
