#include "core/nn/recurrent_parameters.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

bool RecurrentLayerParams::any_trainable() const {
  return weight_ih.requires_grad() || weight_hh.requires_grad() || bias_ih.requires_grad() || bias_hh.requires_grad();
}

std::vector<RecurrentLayerParams> declare_recurrent_layers(ParameterStore& store, const std::string& prefix,
                                                           int64_t input_size, int64_t hidden_size, int64_t num_layers,
                                                           int64_t gates, Rng& rng) {
  if (input_size <= 0 || hidden_size <= 0 || num_layers <= 0)
    throw std::invalid_argument(prefix + ": recurrent layer sizes must be positive (input " +
                                std::to_string(input_size) + ", hidden " + std::to_string(hidden_size) + ", layers " +
                                std::to_string(num_layers) + ")");
  const int64_t GH = gates * hidden_size;
  const float bound = 1.0f / std::sqrt(static_cast<float>(hidden_size));
  std::vector<RecurrentLayerParams> layers;
  for (int64_t l = 0; l < num_layers; ++l) {
    const std::string suffix = "_l" + std::to_string(l);
    RecurrentLayerParams p;
    p.weight_ih = store.declare(prefix + ".weight_ih" + suffix, {GH, l == 0 ? input_size : hidden_size});
    p.weight_hh = store.declare(prefix + ".weight_hh" + suffix, {GH, hidden_size});
    p.bias_ih = store.declare(prefix + ".bias_ih" + suffix, {GH});
    p.bias_hh = store.declare(prefix + ".bias_hh" + suffix, {GH});
    layers.push_back(p);
  }
  // Values are drawn after every declaration: declare() may move the block.
  for (const RecurrentLayerParams& p : layers)
    for (const ParamRef& r : {p.weight_ih, p.weight_hh, p.bias_ih, p.bias_hh})
      for (float& v : r.value_vector()) v = rng.uniform(-bound, bound);
  return layers;
}

int lowest_layer_needing_backward(const std::vector<RecurrentLayerParams>& layers, bool need_input_grad) {
  if (need_input_grad) return 0;
  for (size_t l = 0; l < layers.size(); ++l)
    if (layers[l].any_trainable()) return static_cast<int>(l);
  return static_cast<int>(layers.size());
}

Tensor swap_leading_axes(const Tensor& x, std::string_view where) {
  Tensor out;
  swap_leading_axes_into(x, out, where);
  return out;
}

void swap_leading_axes_into(const Tensor& x, Tensor& out, std::string_view where) {
  if (x.rank() != 3)
    throw std::invalid_argument(std::string(where) + ": expected a (B, T, F) sequence, got " + shape_string(x.shape()));
  const int64_t a = x.dim(0), b = x.dim(1), f = x.dim(2);
  reuse_or_allocate(out, {b, a, f});
  for (int64_t i = 0; i < a; ++i)
    for (int64_t j = 0; j < b; ++j) std::copy_n(x.data() + (i * b + j) * f, f, out.data() + (j * a + i) * f);
}

MatrixMap row_block(Tensor& t, int64_t first_row, int64_t rows) {
  const int64_t cols = t.shape().back();
  return MatrixMap(t.data() + first_row * cols, rows, cols);
}

ConstMatrixMap row_block(const Tensor& t, int64_t first_row, int64_t rows) {
  const int64_t cols = t.shape().back();
  return ConstMatrixMap(t.data() + first_row * cols, rows, cols);
}

void reuse_or_allocate(Tensor& t, const Shape& shape) {
  if (t.shape() != shape) t = Tensor::uninitialized(shape);
}

}  // namespace up
