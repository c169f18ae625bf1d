// GFTM pre-training (phase I): the GFTM, its head, their caches, and the one step
// forward → L_Plan → backward that the phase-I trainer (phases/uniplanner_pipeline.cpp) runs and
// `uniplanner bench gftm` times. The caches live here and are reused, so a step allocates only
// its small per-call tensors.
//
// The store holds gftm.* and gftm_head.* only (the phase trains both). Parameters are declared
// GFTM first, head second, from `rng`: the order UniPlannerModel declares them in, so the same
// seed gives both networks the same initial GFTM.
#pragma once

#include "core/model/gftm.h"
#include "core/model/open_loop_metrics.h"

#include <cstdint>

namespace up {

// Wall-clock seconds of the parts of the last forward_backward (for benchmarks).
struct GftmStepTimes {
  double forward_seconds = 0.0;   // GFTM, head and L_Plan
  double backward_seconds = 0.0;  // head and GFTM backward: writes the gradients
};

// L_Plan and the planner figures of the head's predicted future (no predictor figures).
struct GftmEvaluation {
  float loss = 0.0f;
  model::OpenLoopMetrics metrics;
};

class GftmPretrainingModel {
 public:
  GftmPretrainingModel(ParameterStore& store, const GftmConfig& config, Rng& rng);

  // history (B, T, 5), future (B, 80, 3) -> L_Plan; caches what backward needs.
  float forward(const Tensor& history, const Tensor& future);
  // Backward of the last forward with dL/dL_Plan = dloss: gradients ACCUMULATE into the store
  // (the caller zeroes them).
  void backward(float dloss);
  // The training step: forward, then backward with dloss = 1. Returns L_Plan; a non-finite loss is
  // returned as it is (its gradients are non-finite too) for the data-parallel step to skip or stop on.
  float forward_backward(const Tensor& history, const Tensor& future);

  // The predicted future (B, 80, 3), and L_Plan with the planner ADE, FDE, AHE, FHE against
  // `future`: no caches, no gradients.
  Tensor predict(const Tensor& history) const;
  GftmEvaluation evaluate(const Tensor& history, const Tensor& future) const;

  const Gftm& gftm() const { return gftm_; }
  const GftmStepTimes& last_step_times() const { return times_; }

 private:
  Gftm gftm_;
  GftmHead head_;
  GftmCache gftm_cache_;
  GftmHeadCache head_cache_;
  PlanLossCache loss_cache_;
  GftmStepTimes times_;
};

// GEMM floating-point operations of one pre-training step (forward + backward, no input
// gradient into the history) for batch B and T history steps: the figure behind GFLOP/s.
double gftm_step_flops(const GftmConfig& config, int64_t batch, int64_t history_steps);

}  // namespace up
