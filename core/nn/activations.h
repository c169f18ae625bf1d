// Element-wise activations, as torch.nn.ReLU, GELU (exact erf form), ELU (alpha = 1), Sigmoid, Tanh.
//
//   x (any shape) -> y (same shape)
//
// Stateless: no parameters. Forward saves ONE tensor for backward, the cheapest that determines
// the derivative: the input x for GELU, the output y for the others
//   ReLU    dy/dx = [y > 0]                  (0 at x = 0, as PyTorch)
//   ELU     dy/dx = 1 if y > 0 else y + 1    (= exp(x) for x <= 0)
//   Sigmoid dy/dx = y (1 - y)
//   Tanh    dy/dx = 1 - y^2
//   GELU    y = x Φ(x), dy/dx = Φ(x) + x φ(x)
#pragma once

#include "core/tensor/tensor.h"

#include <string_view>

namespace up {

enum class Activation { kRelu, kGelu, kElu, kSigmoid, kTanh };

std::string_view activation_name(Activation kind);  // "relu", "gelu", ...

struct ActivationCache {
  Tensor saved;  // (same shape as x) x for GELU, y for the others
};

// cache may be null when no backward will follow. The rvalue overload moves x into the cache
// (GELU) or computes in place (the others), so a temporary input is never copied.
Tensor activation_forward(Activation kind, const Tensor& x, ActivationCache* cache);
Tensor activation_forward(Activation kind, Tensor&& x, ActivationCache* cache);
// dy (shape of x) -> dx (shape of x).
Tensor activation_backward(Activation kind, const Tensor& dy, const ActivationCache& cache);

}  // namespace up
