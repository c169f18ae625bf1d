#include "core/nn/linear.h"

#include <cmath>
#include <utility>

namespace up {

Linear::Linear(ParameterStore& store, const std::string& prefix, LinearConfig config, Rng& rng)
    : name_(prefix), config_(config) {
  weight_ = store.declare(prefix + ".weight", {config.out_features, config.in_features});
  const float bound = 1.0f / std::sqrt(static_cast<float>(config.in_features));
  for (float& w : weight_.value_vector()) w = rng.uniform(-bound, bound);
  if (config.bias) {
    bias_ = store.declare(prefix + ".bias", {config.out_features});
    for (float& b : bias_.value_vector()) b = rng.uniform(-bound, bound);
  }
}

Tensor Linear::apply(const Tensor& x) const {
  check_last_dim(x, config_.in_features, name_, "x");
  Shape out_shape = x.shape();
  out_shape.back() = config_.out_features;
  Tensor y = Tensor::uninitialized(out_shape);  // every element written below
  // y = b + x W^T: the GEMM accumulates onto the broadcast bias (one pass over y fewer than
  // Eigen's zero-fill, GEMM, then adding b)
  if (!config_.bias) {
    y.matrix().noalias() = x.matrix() * weight_.value_matrix().transpose();
    return y;
  }
  y.matrix().rowwise() = bias_.value_vector().transpose();
  y.matrix().noalias() += x.matrix() * weight_.value_matrix().transpose();
  return y;
}

Tensor Linear::forward(const Tensor& x, LinearCache* cache) const {
  Tensor y = apply(x);
  if (cache) cache->input = x;
  return y;
}

Tensor Linear::forward(Tensor&& x, LinearCache* cache) const {
  Tensor y = apply(x);
  if (cache) cache->input = std::move(x);
  return y;
}

Tensor Linear::backward(const Tensor& dy, const LinearCache& cache, bool need_input_grad) const {
  const Tensor& x = cache.input;
  check_last_dim(dy, config_.out_features, name_, "dy");
  if (dy.numel() / config_.out_features != x.numel() / config_.in_features)
    throw std::invalid_argument(name_ + ": dy " + shape_string(dy.shape()) + " does not match the cached input " +
                                shape_string(x.shape()));
  // dW += dy^T x ; db += sum over rows of dy
  if (weight_.requires_grad()) {
    weight_.grad_matrix().noalias() += dy.matrix().transpose() * x.matrix();
    weight_.gradient_ready();
  }
  if (config_.bias && bias_.requires_grad()) {
    bias_.grad_vector() += dy.matrix().colwise().sum().transpose();
    bias_.gradient_ready();
  }
  if (!need_input_grad) return Tensor();
  // dx = dy W
  Tensor dx = Tensor::uninitialized(x.shape());
  dx.matrix().noalias() = dy.matrix() * weight_.value_matrix();
  return dx;
}

}  // namespace up
