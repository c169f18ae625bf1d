#include "core/activations.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace up {

namespace {

constexpr float kInvSqrt2 = 0.70710678118654752f;
constexpr float kInvSqrt2Pi = 0.39894228040143268f;

float apply(Activation kind, float x) {
  switch (kind) {
    case Activation::kRelu: return x > 0.0f ? x : 0.0f;
    case Activation::kGelu: return 0.5f * x * (1.0f + std::erf(x * kInvSqrt2));
    case Activation::kElu: return x > 0.0f ? x : std::expm1(x);
    case Activation::kSigmoid: return 1.0f / (1.0f + std::exp(-x));
    case Activation::kTanh: return std::tanh(x);
  }
  return x;
}

// Derivative from the saved value s (x for GELU, y otherwise).
float derivative(Activation kind, float s) {
  switch (kind) {
    case Activation::kRelu: return s > 0.0f ? 1.0f : 0.0f;
    case Activation::kGelu:
      return 0.5f * (1.0f + std::erf(s * kInvSqrt2)) + s * kInvSqrt2Pi * std::exp(-0.5f * s * s);
    case Activation::kElu: return s > 0.0f ? 1.0f : s + 1.0f;
    case Activation::kSigmoid: return s * (1.0f - s);
    case Activation::kTanh: return 1.0f - s * s;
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
  Tensor y(x.shape());
  const float* in = x.data();
  float* out = y.data();
  for (int64_t i = 0; i < x.numel(); ++i) out[i] = apply(kind, in[i]);
  if (cache) cache->saved = kind == Activation::kGelu ? x : y;
  return y;
}

Tensor activation_backward(Activation kind, const Tensor& dy, const ActivationCache& cache) {
  if (dy.shape() != cache.saved.shape())
    throw std::invalid_argument(std::string(activation_name(kind)) + ": dy " +
                                shape_string(dy.shape()) + " does not match the forward shape " +
                                shape_string(cache.saved.shape()));
  // dx = dy * f'(x)
  Tensor dx(dy.shape());
  const float* saved = cache.saved.data();
  const float* g = dy.data();
  float* out = dx.data();
  for (int64_t i = 0; i < dy.numel(); ++i) out[i] = g[i] * derivative(kind, saved[i]);
  return dx;
}

}  // namespace up
