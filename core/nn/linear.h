// Linear layer, y = x W^T + b, as torch.nn.Linear (weight (O, I), bias (O)).
//
//   x  (N..., I)   any leading axes, flattened to rows
//   y  (N..., O)
//
// Initialisation as PyTorch's default: W, b ~ U(-1/sqrt(I), 1/sqrt(I)).
// Backward accumulates dW, db (skipped when the parameters are frozen) and returns dx when asked.
#pragma once

#include "core/tensor/parameter_store.h"
#include "core/tensor/random.h"
#include "core/tensor/tensor.h"

#include <string>

namespace up {

struct LinearConfig {
  int64_t in_features = 0;
  int64_t out_features = 0;
  bool bias = true;
};

struct LinearCache {
  Tensor input;  // (N..., I) the forward input, needed for dW
};

class Linear {
 public:
  Linear() = default;
  Linear(ParameterStore& store, const std::string& prefix, LinearConfig config, Rng& rng);

  // cache may be null when no backward will follow (inference). The cache keeps a copy of x;
  // pass x as an rvalue when the caller is done with it, and the cache takes its buffer instead.
  Tensor forward(const Tensor& x, LinearCache* cache) const;
  Tensor forward(Tensor&& x, LinearCache* cache) const;
  // dy (N..., O) -> dx (N..., I), or an empty tensor when need_input_grad is false.
  Tensor backward(const Tensor& dy, const LinearCache& cache, bool need_input_grad) const;

  const LinearConfig& config() const { return config_; }
  ParamRef weight() const { return weight_; }
  ParamRef bias() const { return bias_; }

 private:
  Tensor apply(const Tensor& x) const;  // y = x W^T + b, nothing cached

  std::string name_;
  LinearConfig config_;
  ParamRef weight_;  // (O, I)
  ParamRef bias_;    // (O), invalid when config_.bias is false
};

}  // namespace up
