#include "core/nn/layer_norm.h"

#include <cmath>
#include <stdexcept>

namespace up {

LayerNorm::LayerNorm(ParameterStore& store, const std::string& prefix, LayerNormConfig config)
    : name_(prefix), config_(config) {
  weight_ = store.declare(prefix + ".weight", {config.features});
  bias_ = store.declare(prefix + ".bias", {config.features});
  weight_.value_vector().setOnes();
}

Tensor LayerNorm::forward(const Tensor& x, LayerNormCache* cache) const {
  check_last_dim(x, config_.features, name_, "x");
  const ConstMatrixMap in = x.matrix();  // (rows, D)
  const float inv_d = 1.0f / static_cast<float>(config_.features);
  Tensor normalized = Tensor::uninitialized(x.shape());  // every row written below
  MatrixMap xhat = normalized.matrix();                  // (rows, D)
  Eigen::VectorXf inv_std(in.rows());                    // (rows)
  for (Eigen::Index r = 0; r < in.rows(); ++r) {
    const float mean = in.row(r).sum() * inv_d;
    xhat.row(r).array() = in.row(r).array() - mean;
    const float var = xhat.row(r).squaredNorm() * inv_d;
    inv_std[r] = 1.0f / std::sqrt(var + config_.eps);
    xhat.row(r) *= inv_std[r];
  }
  Tensor y = Tensor::uninitialized(x.shape());
  // y = x̂ ⊙ weight + bias
  y.matrix().array() = (xhat.array().rowwise() * weight_.value_vector().transpose().array()).rowwise() +
                       bias_.value_vector().transpose().array();
  if (cache) {
    cache->normalized = std::move(normalized);
    cache->inv_std = std::move(inv_std);
  }
  return y;
}

Tensor LayerNorm::backward(const Tensor& dy, const LayerNormCache& cache, bool need_input_grad) const {
  const Tensor& normalized = cache.normalized;
  if (dy.shape() != normalized.shape())
    throw std::invalid_argument(name_ + ": dy " + shape_string(dy.shape()) + " does not match the forward shape " +
                                shape_string(normalized.shape()));
  const ConstMatrixMap g = dy.matrix();             // (rows, D)
  const ConstMatrixMap xhat = normalized.matrix();  // (rows, D)
  // dweight += Σ_rows dy ⊙ x̂ ; dbias += Σ_rows dy
  if (weight_.requires_grad()) {
    weight_.grad_vector() += (g.array() * xhat.array()).colwise().sum().matrix().transpose();
    weight_.gradient_ready();
  }
  if (bias_.requires_grad()) {
    bias_.grad_vector() += g.colwise().sum().transpose();
    bias_.gradient_ready();
  }
  if (!need_input_grad) return Tensor();
  // dx̂ = dy ⊙ weight ; dx = rstd (dx̂ − mean(dx̂) − x̂ mean(dx̂ ⊙ x̂))
  Tensor dx = Tensor::uninitialized(dy.shape());
  MatrixMap out = dx.matrix();
  const float inv_d = 1.0f / static_cast<float>(config_.features);
  const auto weight = weight_.value_vector().transpose().array();
  for (Eigen::Index r = 0; r < g.rows(); ++r) {
    const Eigen::ArrayXf dxhat = (g.row(r).array() * weight).transpose();
    const float mean_dxhat = dxhat.sum() * inv_d;
    const float mean_dxhat_xhat = (dxhat * xhat.row(r).transpose().array()).sum() * inv_d;
    out.row(r).array() = cache.inv_std[r] * (dxhat.transpose() - mean_dxhat - xhat.row(r).array() * mean_dxhat_xhat);
  }
  return dx;
}

}  // namespace up
