#include "core/gftm_pretraining.h"

#include <cmath>
#include <stdexcept>

namespace up {

GftmPretrainingModel::GftmPretrainingModel(ParameterStore& store, GftmConfig config, Rng& rng)
    : gftm_(store, config, rng), head_(store, config, rng) {}

float GftmPretrainingModel::forward_backward(const Tensor& history, const Tensor& future, int64_t step) {
  const Tensor predicted = head_.forward(gftm_.forward(history, &gftm_cache_), &head_cache_);
  const float loss = plan_loss_forward(predicted, future, &loss_cache_);
  if (!std::isfinite(loss))
    throw std::runtime_error("GFTM pre-training step " + std::to_string(step) + ": L_Plan is not finite (" +
                             std::to_string(loss) + ")");
  gftm_.backward(head_.backward(plan_loss_backward(1.0f, loss_cache_), head_cache_), gftm_cache_);
  return loss;
}

Tensor GftmPretrainingModel::predict(const Tensor& history) const {
  return head_.forward(gftm_.forward(history, nullptr), nullptr);
}

double gftm_step_flops(const GftmConfig& config, int64_t batch, int64_t history_steps) {
  const double B = static_cast<double>(batch), T = static_cast<double>(history_steps);
  const double I = static_cast<double>(config.history_features), H = static_cast<double>(config.hidden);
  const double out = static_cast<double>(config.future_steps * config.future_features);
  // Recurrent branches (G gates): forward x W_ih^T and h W_hh^T over T steps; backward
  // dh = da W_hh, dW_hh and dW_ih (no dx: the history is data).
  auto branch = [&](double G) { return 2.0 * B * T * G * H * (I + H) + 2.0 * B * T * G * H * (2.0 * H + I); };
  // Linear layers: forward, dW and dx each one GEMM of the same size.
  const double linear = 3.0 * 2.0 * B * (2.0 * H * H + H * 2.0 * H + 2.0 * H * out);
  return branch(4.0) + branch(3.0) + linear;
}

}  // namespace up
