// Bucketed, overlapped gradient all-reduce over the ParameterStore's contiguous gradient block.
//
// Per step:  begin_backward()  ->  backward (layers call gradient_ready(id))  ->  finish(...)
//
// * The trainable gradients are grouped into buckets (dist/gradient_buckets.h, reverse layer
//   order, frozen parameters excluded); each bucket is one contiguous range of the gradient
//   block. When every parameter of a bucket has reported ready, the in-place SUM of its range is
//   started on a BucketReducer (dist/bucket_reducer.h: a reduction thread by default, or
//   MPI_Iallreduce), so communication overlaps with the rest of backward. The last bucket is
//   ready only when backward ends: finish() starts it, with the status flags, and the training
//   thread reduces both itself (BucketReducer::start_before_wait), with no thread wake-up.
// * Buckets are started strictly in bucket-index order on every rank (a bucket that becomes ready
//   early waits for its predecessors), which is what keeps ranks matched: MPI pairs collectives by
//   issue order. The plan's fingerprint is compared across ranks whenever the plan is (re)built.
// * Progress: the reduction thread is inside MPI while it reduces; the nonblocking engine is
//   polled from every gradient_ready hook and by a progress thread. stats() reports how many
//   buckets completed before finish() was called: the measured overlap.
// * How often a parameter reports ready per step is learned on the first step after the plan is
//   built (that step starts every bucket in finish()). A parameter that reports again after its
//   bucket has started was written while MPI was reducing it: finish() then throws
//   LateGradientError on every rank (the step's gradients are unusable) and relearns, so the
//   next step is correct. Layers report a parameter once, at the end of its last accumulation.
// * Each bucket is scaled by `scale` (1 / world size by default, so the SUM is the gradient of
//   the mean loss over the global batch) and checked for finiteness in one pass over the rank's
//   own values just before its all-reduce starts, as PyTorch DDP divides a bucket before reducing
//   it. During backward that pass runs while the earlier buckets are being reduced, and finish()
//   has nothing left to do to a bucket once it is summed. With the default scale, dividing
//   first also means the SUM of finite values cannot overflow (each term is at most
//   FLT_MAX / world), so "every rank's gradient is finite" is "the reduced gradient is finite".
// * finish() agrees with every rank on a few status flags (late buckets, non-finite losses and
//   gradients by rank) in one small all-reduce queued on the reducer behind the last bucket (one
//   collective at a time per process).
//
// In a world of one there is nothing to reduce: finish() only checks finiteness and scales.
// Frozen parameters' gradients are never touched. Not thread-safe: call from the training thread.
#pragma once

#include "core/tensor/parameter_store.h"
#include "dist/bucket_reducer.h"
#include "dist/communicator.h"
#include "dist/gradient_buckets.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

namespace up::dist {

struct GradientSyncConfig {
  int64_t bucket_bytes = int64_t{1} << 20;  // 1 MiB: the first-bucket size of PyTorch DDP
  bool overlap = true;                      // false: start every bucket in finish() (the no-overlap baseline)
  ReductionEngine engine = ReductionEngine::kReductionThread;
  std::chrono::microseconds progress_interval{100};  // nonblocking engine: 0 = hooks only
  float scale = 0.0f;  // applied to each rank's gradient before the SUM; <= 0: 1 / world size
};

// What the ranks agreed on in finish(): identical on every rank.
struct SyncAgreement {
  std::vector<int> ranks_with_non_finite_loss;      // from finish()'s local_loss argument
  std::vector<int> ranks_with_non_finite_gradient;  // a NaN or Inf in the rank's own gradient
  bool all_finite() const { return ranks_with_non_finite_loss.empty() && ranks_with_non_finite_gradient.empty(); }
};

struct GradientSyncStats {
  int buckets = 0;
  int started_during_backward = 0;  // buckets whose all-reduce began inside a gradient_ready hook
  int completed_before_finish = 0;  // buckets already reduced when finish() was entered
  int64_t reduced_bytes = 0;
  double finish_seconds = 0.0;  // time finish() blocked the step: the exposed communication
  // CPU time the reducer's own thread used from begin_backward() to the end of finish(): what
  // the communication took from the compute cores while backward ran.
  double helper_cpu_seconds = 0.0;
};

// Thrown by finish() on every rank when some rank's parameter reported gradient_ready again after
// its bucket's all-reduce had started.
class LateGradientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GradientSync {
 public:
  GradientSync(const Communicator& comm, ParameterStore& store, GradientSyncConfig config = {});
  ~GradientSync();  // uninstalls the gradient_ready hook
  GradientSync(const GradientSync&) = delete;
  GradientSync& operator=(const GradientSync&) = delete;

  // Call before backward, after zero_grad. Rebuilds the plan if the frozen set changed.
  void begin_backward();
  // Call after backward on every rank. local_loss is only checked for finiteness.
  SyncAgreement finish(float local_loss);

  const BucketPlan& plan() const { return plan_; }
  const GradientSyncStats& stats() const { return stats_; }  // of the last finished step

 private:
  struct BucketState {
    int waiting = 0;  // parameters of the bucket still expected to report ready
    bool started = false;
    bool late = false;
  };

  void on_gradient_ready(int id);
  void rebuild_plan();
  void reset_step_state();
  void start_ready_buckets();  // in index order, while the next bucket is ready (but the last)
  // caller_waits: started by finish(), which waits for it next (BucketReducer::start_before_wait)
  void start_bucket(int index, bool caller_waits);
  std::span<float> range(int index);
  [[noreturn]] void throw_late();  // names the buckets status_ flags as late
  void relearn_expected_arrivals();
  void start_status_agreement(float local_loss);  // fills status_ and queues its all-reduce
  SyncAgreement finish_alone(float local_loss, std::chrono::steady_clock::time_point t0);
  float scale() const;  // config_.scale, or 1 / world size

  const Communicator& comm_;
  ParameterStore& store_;
  GradientSyncConfig config_;
  BucketPlan plan_;
  std::vector<bool> frozen_at_plan_;    // (store.count()) frozen flags the plan was built from
  std::vector<BucketState> state_;      // (buckets)
  std::vector<int> expected_arrivals_;  // (store.count()) gradient_ready calls per step
  std::vector<int> arrivals_;           // (store.count()) this step's calls so far
  std::vector<float> status_;           // (buckets + 2 world) flags agreed in finish(), see .cpp
  bool local_gradient_finite_ = true;   // of the buckets scaled so far this step
  bool learning_arrivals_ = true;
  bool in_backward_ = false;
  int next_to_start_ = 0;
  double helper_cpu_at_begin_ = 0.0;  // reducer_->helper_cpu_seconds() at begin_backward()
  GradientSyncStats stats_;
  std::unique_ptr<BucketReducer> reducer_;  // null in a world of one
};

}  // namespace up::dist
