#include "core/model/gftm_pretraining.h"

#include <chrono>

namespace up {

GftmPretrainingModel::GftmPretrainingModel(ParameterStore& store, const GftmConfig& config, Rng& rng)
    : gftm_(store, config, rng), head_(store, config, rng) {}

float GftmPretrainingModel::forward(const Tensor& history, const Tensor& future) {
  const Tensor predicted = head_.forward(gftm_.forward(history, &gftm_cache_), &head_cache_);  // (B, 80, 3)
  return plan_loss_forward(predicted, future, &loss_cache_);
}

void GftmPretrainingModel::backward(float dloss) {
  gftm_.backward(head_.backward(plan_loss_backward(dloss, loss_cache_), head_cache_), gftm_cache_);
}

float GftmPretrainingModel::forward_backward(const Tensor& history, const Tensor& future) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const float loss = forward(history, future);
  const Clock::time_point forward_done = Clock::now();
  backward(1.0f);
  times_ = {.forward_seconds = std::chrono::duration<double>(forward_done - start).count(),
            .backward_seconds = std::chrono::duration<double>(Clock::now() - forward_done).count()};
  return loss;
}

Tensor GftmPretrainingModel::predict(const Tensor& history) const {
  return head_.forward(gftm_.forward(history, nullptr), nullptr);
}

GftmEvaluation GftmPretrainingModel::evaluate(const Tensor& history, const Tensor& future) const {
  const Tensor predicted = predict(history);  // (B, F, 3)
  const int64_t B = predicted.dim(0), F = predicted.dim(1);
  // No neighbours: (B, 0, F, 2) and (B, 0, F, 3) leave the predictor figures at zero.
  return {.loss = plan_loss_forward(predicted, future, nullptr),
          .metrics = model::open_loop_metrics(predicted, future, Tensor({B, 0, F, 2}), Tensor({B, 0, F, 3}))};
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
