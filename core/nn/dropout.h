// Dropout with a counter-based mask, as torch.nn.Dropout(p) in distribution (not in bits):
// in training an element is kept with probability 1 − p and scaled by 1 / (1 − p), else zeroed;
// in evaluation (or p = 0) it is the identity.
//
//   x (any shape) -> y (same shape)
//
// The mask is a pure function of (seed, step, layer stream, invocation, element index):
//   keep_i = u_i >= round(p · 2^16),  key = hash(seed, step, stream, invocation)
// where u_i is a 16-bit draw: one 32-bit counter hash of the key gives the draws of two
// elements (core/nn/dropout.cpp), so p is honoured to 1/65536 and the mask costs a few integer
// operations per element, vectorised. Element i's draw does not depend on the tensor's size.
// Re-running a step (after a checkpoint restore, or to debug) reproduces it exactly, and no
// random state is carried. The stream is a hash of the layer's name, so two dropout layers never
// share masks; `invocation` separates several calls of one layer in a step (a shared module run
// per agent: the caller passes a copy of the step with invocation = agent index down the module). Ranks wanting different masks give different seeds.
// Backward recomputes the mask from the cached key instead of storing it.
#pragma once

#include "core/tensor/tensor.h"

#include <cstdint>
#include <string>

namespace up {

struct DropoutConfig {
  float p = 0.0f;  // probability of zeroing an element, in [0, 1]
};

// What every dropout layer of a model needs to know about the current step.
struct DropoutStep {
  uint64_t seed = 0;
  uint64_t step = 0;
  bool training = false;
  uint64_t invocation = 0;  // distinct per call of a shared module within one step
};

struct DropoutCache {
  bool active = false;  // false: forward was the identity
  uint64_t key = 0;     // the mask's hash key
  Shape shape;          // the forward shape
};

class Dropout {
 public:
  Dropout() = default;
  Dropout(const std::string& name, DropoutConfig config);

  Tensor forward(const Tensor& x, const DropoutStep& step, DropoutCache* cache) const;
  // dy -> dx = dy ⊙ mask / (1 − p)
  Tensor backward(const Tensor& dy, const DropoutCache& cache) const;
  // The same in place: no copy at all when the layer is inactive (evaluation or p = 0).
  void forward_inplace(Tensor& x, const DropoutStep& step, DropoutCache* cache) const;
  void backward_inplace(Tensor& dy, const DropoutCache& cache) const;

  // For layers that apply the mask piece by piece (attention, per head), without a tensor:
  // the cache a forward of `shape` would fill, and the mask of the flat elements
  // [first, first + count) of such a tensor applied in place to values[0, count).
  DropoutCache plan(const DropoutStep& step, const Shape& shape) const;
  void apply_to_range(float* values, int64_t first, int64_t count, const DropoutCache& cache) const;

  // True when forward would change its input (training with p > 0).
  bool active(const DropoutStep& step) const { return step.training && config_.p > 0.0f; }
  const DropoutConfig& config() const { return config_; }

 private:
  // values[0, count) = x[first, first + count) ⊙ keep / (1 − p), in place.
  void apply_mask(float* values, int64_t first, int64_t count, uint64_t key) const;

  std::string name_;
  DropoutConfig config_;
  uint64_t stream_ = 0;  // FNV-1a hash of name_
};

}  // namespace up
