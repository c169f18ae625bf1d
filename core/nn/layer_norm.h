// Layer normalisation over the last axis, as torch.nn.LayerNorm(D) (weight (D) = 1, bias (D) = 0,
// eps = 1e-5, biased variance).
//
//   x (N..., D) -> y (N..., D)
//   x̂ = (x − mean) · rstd,  rstd = 1 / sqrt(var + eps),  y = x̂ ⊙ weight + bias
//
// Backward accumulates dweight, dbias (skipped when frozen) and returns dx when asked.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/tensor.h"

#include <string>

namespace up {

struct LayerNormConfig {
  int64_t features = 0;  // D
  float eps = 1e-5f;
};

struct LayerNormCache {
  Tensor normalized;        // (N..., D) x̂
  Eigen::VectorXf inv_std;  // (rows) rstd per row
};

class LayerNorm {
 public:
  LayerNorm() = default;
  LayerNorm(ParameterStore& store, const std::string& prefix, LayerNormConfig config);

  Tensor forward(const Tensor& x, LayerNormCache* cache) const;
  // dy (N..., D) -> dx (N..., D), or an empty tensor when need_input_grad is false.
  Tensor backward(const Tensor& dy, const LayerNormCache& cache, bool need_input_grad) const;

  const LayerNormConfig& config() const { return config_; }

 private:
  std::string name_;
  LayerNormConfig config_;
  ParamRef weight_;  // (D)
  ParamRef bias_;    // (D)
};

}  // namespace up
