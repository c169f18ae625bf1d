#include "core/nn/activations.h"

#include <unsupported/Eigen/SpecialFunctions>  // vectorised erf for GELU

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace up {

namespace {

constexpr float kInvSqrt2 = 0.70710678118654752f;
constexpr float kInvSqrt2Pi = 0.39894228040143268f;

float apply(Activation kind, float x) {
  switch (kind) {
    case Activation::kRelu: return x > 0.0f ? x : 0.0f;
    case Activation::kElu: return x > 0.0f ? x : std::expm1(x);
    case Activation::kSigmoid: return 1.0f / (1.0f + std::exp(-x));
    case Activation::kTanh: return std::tanh(x);
    case Activation::kGelu: break;  // vectorised in activation_forward
  }
  return x;
}

// Derivative from the saved output s (GELU is vectorised separately).
float derivative(Activation kind, float s) {
  switch (kind) {
    case Activation::kRelu: return s > 0.0f ? 1.0f : 0.0f;
    case Activation::kElu: return s > 0.0f ? 1.0f : s + 1.0f;
    case Activation::kSigmoid: return s * (1.0f - s);
    case Activation::kTanh: return 1.0f - s * s;
    case Activation::kGelu: break;  // vectorised in activation_backward
  }
  return 1.0f;
}

}  // namespace

std::string_view activation_name(Activation kind) {
  switch (kind) {
    case Activation::kRelu: return "relu";
    case Activation::kGelu: return "gelu";
    case Activation::kElu: return "elu";
    case Activation::kSigmoid: return "sigmoid";
    case Activation::kTanh: return "tanh";
  }
  return "?";
}

Tensor activation_forward(Activation kind, const Tensor& x, ActivationCache* cache) {
  return activation_forward(kind, Tensor(x), cache);
}

Tensor activation_forward(Activation kind, Tensor&& x, ActivationCache* cache) {
  const bool keeps_input = kind == Activation::kGelu && cache;
  Tensor y = keeps_input ? Tensor::uninitialized(x.shape()) : std::move(x);
  if (kind == Activation::kGelu) {
    // y = ½ x (1 + erf(x / √2)), vectorised (GELU dominates the FFN's element-wise cost)
    const auto in = (keeps_input ? x : y).vector().array();
    y.vector().array() = 0.5f * in * (1.0f + (in * kInvSqrt2).erf());
  } else {
    float* out = y.data();
    for (int64_t i = 0; i < y.numel(); ++i) out[i] = apply(kind, out[i]);
  }
  if (cache) cache->saved = keeps_input ? std::move(x) : y;
  return y;
}

Tensor activation_backward(Activation kind, const Tensor& dy, const ActivationCache& cache) {
  if (dy.shape() != cache.saved.shape())
    throw std::invalid_argument(std::string(activation_name(kind)) + ": dy " + shape_string(dy.shape()) +
                                " does not match the forward shape " + shape_string(cache.saved.shape()));
  // dx = dy * f'(x)
  Tensor dx = Tensor::uninitialized(dy.shape());  // every element written below
  if (kind == Activation::kGelu) {
    // f'(x) = Φ(x) + x φ(x), vectorised
    const auto x = cache.saved.vector().array();
    dx.vector().array() =
        dy.vector().array() * (0.5f * (1.0f + (x * kInvSqrt2).erf()) + x * kInvSqrt2Pi * (-0.5f * x.square()).exp());
    return dx;
  }
  const float* saved = cache.saved.data();
  const float* g = dy.data();
  float* out = dx.data();
  for (int64_t i = 0; i < dy.numel(); ++i) out[i] = g[i] * derivative(kind, saved[i]);
  return dx;
}

}  // namespace up
