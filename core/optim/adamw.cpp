#include "core/optim/adamw.h"

#include <cmath>
#include <stdexcept>

namespace up {

AdamW::AdamW(ParameterStore& store, AdamWConfig config)
    : store_(store),
      config_(config),
      exp_avg_(static_cast<size_t>(store.numel()), 0.0f),
      exp_avg_sq_(static_cast<size_t>(store.numel()), 0.0f) {
  if (!(config.lr >= 0.0f) || !(config.eps >= 0.0f) || !(config.weight_decay >= 0.0f) ||
      !(config.beta1 >= 0.0f && config.beta1 < 1.0f) || !(config.beta2 >= 0.0f && config.beta2 < 1.0f))
    throw std::invalid_argument("AdamW: invalid configuration (lr, eps, weight_decay >= 0; betas in [0, 1))");
}

void AdamW::step(float lr) {
  if (static_cast<int64_t>(exp_avg_.size()) != store_.numel())
    throw std::logic_error("AdamW: the parameter store grew after the optimiser was created");
  ++step_;
  // Scalars as PyTorch computes them: in double, then used against float tensors.
  const double bias_correction1 = 1.0 - std::pow(static_cast<double>(config_.beta1), static_cast<double>(step_));
  const double bias_correction2 = 1.0 - std::pow(static_cast<double>(config_.beta2), static_cast<double>(step_));
  const float step_size = static_cast<float>(lr / bias_correction1);
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bias_correction2));
  const float decay = static_cast<float>(1.0 - static_cast<double>(lr) * config_.weight_decay);
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  float* value = store_.values().data();
  const float* grad = store_.grads().data();
  float* m = exp_avg_.data();
  float* v = exp_avg_sq_.data();
  for (const ElementRange& r : trainable_ranges(store_)) {
    for (int64_t k = r.begin; k < r.end; ++k) {
      const float g = grad[k];
      value[k] *= decay;
      m[k] = b1 * m[k] + (1.0f - b1) * g;
      v[k] = b2 * v[k] + (1.0f - b2) * g * g;
      value[k] -= step_size * (m[k] / (std::sqrt(v[k]) * inv_sqrt_bc2 + eps));
    }
  }
}

}  // namespace up
