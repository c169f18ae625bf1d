// DataParallel: the per-step API the training coordinator calls to train data-parallel.
//
//   DataParallel dp(comm, store, config);
//   dp.broadcast_parameters();                  // at start and after EVERY resume (rank 0 wins)
//   for each step:
//     dp.begin_step(step);                      // arms the watchdog, zeroes grads, opens buckets
//     loss = model.forward(local batch); model.backward();   // buckets all-reduce as they fill
//     StepOutcome outcome = dp.finish_gradients(loss);       // grads = mean over the global batch
//     if (outcome.apply) optimizer.step(store);
//     dp.end_step();                            // periodic checksum, disarms the watchdog
//
// Every rank must make the same calls in the same order; the outcome and every error are agreed
// by all ranks, so no rank is left waiting in a collective:
// * a non-finite loss or gradient on any rank -> every rank skips the step (outcome.apply false)
//   or every rank throws NonFiniteStepError (policy stop);
// * a gradient written after its bucket started (dist/gradient_sync.h) -> every rank skips;
// * parameters that differ across ranks at a checksum step -> every rank throws
//   RanksDivergedError (dist/parameter_agreement.h);
// * a step that takes longer than step_timeout_seconds -> MPI_Abort of the whole job, with a
//   message naming the rank and step (dist/watchdog.h).
#pragma once

#include "core/tensor/parameter_store.h"
#include "dist/communicator.h"
#include "dist/gradient_sync.h"
#include "dist/non_finite_policy.h"
#include "dist/parameter_agreement.h"
#include "dist/watchdog.h"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace up::dist {

struct DataParallelConfig {
  GradientSyncConfig sync;
  NonFinitePolicy on_non_finite = NonFinitePolicy::kSkipStep;
  int64_t checksum_every_steps = 100;  // 0: never (check_parameters() can still be called)
  double step_timeout_seconds = 0.0;   // 0: no watchdog
};

class NonFiniteStepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StepOutcome {
  bool apply = true;   // false: skip the optimizer update (gradients are zeroed)
  std::string reason;  // why the step was skipped, naming the ranks; empty when applied
  GradientSyncStats sync;
};

class DataParallel {
 public:
  DataParallel(const Communicator& comm, ParameterStore& store, DataParallelConfig config = {});

  void broadcast_parameters();
  void begin_step(int64_t step);
  StepOutcome finish_gradients(float local_loss);
  void end_step();
  void check_parameters();  // checksum now (collective)

  // The mean of a per-rank metric, weighted by each rank's sample count (collective).
  double mean_over_ranks(double local_sum, double local_count) const;

  const Communicator& comm() const { return comm_; }
  int64_t skipped_steps() const { return skipped_steps_; }

 private:
  const Communicator& comm_;
  ParameterStore& store_;
  DataParallelConfig config_;
  GradientSync sync_;
  std::unique_ptr<StepWatchdog> watchdog_;  // null when step_timeout_seconds is 0
  int64_t step_ = -1;
  int64_t skipped_steps_ = 0;
};

}  // namespace up::dist
