// One GFTM pre-training model (phase I): the GFTM, its head, their caches, and the step
// forward → L_Plan → backward that the phase-I trainer and `uniplanner bench gftm` both run.
// The caches live here and are reused, so a step allocates only its small per-call tensors.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/model/gftm.h"

namespace up {

// Wall-clock seconds of the parts of the last forward_backward (for benchmarks).
struct GftmStepTimes {
  double forward_seconds = 0.0;   // GFTM, head and L_Plan
  double backward_seconds = 0.0;  // head and GFTM backward: writes the gradients
};

class GftmPretrainingModel {
 public:
  GftmPretrainingModel(ParameterStore& store, GftmConfig config, Rng& rng);

  // history (B, T, 5), future (B, 80, 3): forward, L_Plan, backward (gradients accumulate into
  // the store; the caller zeroes them). Returns the loss; a non-finite loss throws naming `step`
  // before any gradient is written.
  float forward_backward(const Tensor& history, const Tensor& future, int64_t step);
  // The predicted future (B, 80, 3) without caching (evaluation).
  Tensor predict(const Tensor& history) const;

  const Gftm& gftm() const { return gftm_; }
  const GftmHead& head() const { return head_; }
  const GftmStepTimes& last_step_times() const { return times_; }

 private:
  Gftm gftm_;
  GftmHead head_;
  GftmCache gftm_cache_;
  GftmHeadCache head_cache_;
  PlanLossCache loss_cache_;
  GftmStepTimes times_;
};

// The same step on `threads` threads: the batch is split into contiguous shards, each run by its
// own replica (a private parameter store whose values are copied from `store` at every step), and
// the shard gradients are summed into `store` weighted by shard size, so the result equals the
// one-model step up to float rounding (L_Plan is a mean over samples). Frozen flags follow
// `store`. With threads = 1 it runs the one model directly. With more, store's gradient_ready
// callbacks fire during shard 0's backward, before the merge: data-parallel runs over MPI use one
// thread per rank instead.
class ThreadedGftmPretraining {
 public:
  ThreadedGftmPretraining(ParameterStore& store, GftmConfig config, Rng& rng, int threads);
  ~ThreadedGftmPretraining();
  float forward_backward(const Tensor& history, const Tensor& future, int64_t step);
  int threads() const { return static_cast<int>(replicas_.size()) + 1; }
  // Shard 0's parts of the last step (with threads > 1 the merge is in neither).
  const GftmStepTimes& last_step_times() const { return model_.last_step_times(); }

 private:
  struct Replica;
  ParameterStore& store_;
  GftmPretrainingModel model_;                      // shard 0, on store_ itself
  std::vector<std::unique_ptr<Replica>> replicas_;  // shards 1..threads-1
};

// GEMM floating-point operations of one pre-training step (forward + backward, no input
// gradient into the history) for batch B and T history steps: the figure behind GFLOP/s.
double gftm_step_flops(const GftmConfig& config, int64_t batch, int64_t history_steps);

}  // namespace up
