// AdamW with PyTorch semantics (torch.optim.AdamW, amsgrad off), over a ParameterStore's
// contiguous value and gradient blocks. Frozen parameters are skipped: their values and moments
// stay untouched. One step, for every trainable element with gradient g:
//   θ ← θ (1 − lr λ)                                   (decoupled weight decay)
//   m ← β1 m + (1 − β1) g          v ← β2 v + (1 − β2) g²
//   θ ← θ − lr / (1 − β1^t) · m / (sqrt(v) / sqrt(1 − β2^t) + ε)
// The moments have the store's layout (numel), so a checkpoint saves them as two blobs.
#pragma once

#include "core/optim/trainable_ranges.h"
#include "core/tensor/parameter_store.h"

#include <cstdint>
#include <span>
#include <vector>

namespace up {

struct AdamWConfig {
  float lr = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 1e-2f;
};

class AdamW {
 public:
  AdamW(ParameterStore& store, AdamWConfig config);

  // One update with the current gradients at learning rate lr (MultiStepLR sets it per epoch).
  void step(float lr);
  void step() { step(config_.lr); }

  const AdamWConfig& config() const { return config_; }
  int64_t steps_taken() const { return step_; }
  // Checkpoint state: the step count and both moment blocks (store layout).
  std::span<float> exp_avg() { return exp_avg_; }
  std::span<float> exp_avg_sq() { return exp_avg_sq_; }
  void set_steps_taken(int64_t step) { step_ = step; }

 private:
  ParameterStore& store_;
  AdamWConfig config_;
  int64_t step_ = 0;
  std::vector<float> exp_avg_;     // (store numel) m
  std::vector<float> exp_avg_sq_;  // (store numel) v
};

}  // namespace up
