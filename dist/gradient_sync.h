// Bucketed, overlapped gradient all-reduce over the ParameterStore's contiguous gradient block.
//
// Per step:  begin_backward()  ->  backward (layers call gradient_ready(id))  ->  finish(...)
//
// * The trainable gradients are grouped into buckets (dist/gradient_buckets.h, reverse layer
//   order, frozen parameters excluded). When every parameter of a bucket has reported ready, the
//   bucket's gradients are copied into its own buffer and an MPI_Iallreduce(SUM) is started, so
//   communication overlaps with the rest of backward.
// * Buckets are started strictly in bucket-index order on every rank (a bucket that becomes ready
//   early waits for its predecessors), which is what keeps ranks matched: MPI pairs collectives by
//   issue order. The plan's fingerprint is compared across ranks whenever the plan is (re)built.
// * Progress: Open MPI advances non-blocking collectives only inside MPI calls. Every
//   gradient_ready hook tests the oldest outstanding request, and while buckets are in flight a
//   progress thread (dist/progress_thread.h) polls MPI every progress_interval. stats() reports
//   how many buckets completed before finish() was called: the measured overlap.
// * How often a parameter reports ready per step is learned on the first step after the plan is
//   built (that step starts every bucket in finish()). A parameter that reports again after its
//   bucket was started makes the bucket "late": finish() then re-reduces it from the gradient
//   block (which was only copied, never reduced in place), on every rank, and relearns.
// * finish() waits, agrees with every rank on a few status flags in one small all-reduce, and
//   writes scale * SUM over ranks back into the gradient block (scale = 1 / world size by
//   default, so the result is the gradient of the mean loss over the global batch).
//
// In a world of one there is nothing to reduce: finish() only checks finiteness and scales.
// Frozen parameters' gradients are never touched. Not thread-safe: call from the training thread.
#pragma once

#include "core/parameter_store.h"
#include "dist/communicator.h"
#include "dist/gradient_buckets.h"
#include "dist/progress_thread.h"

#include <chrono>
#include <cstdint>
#include <vector>

namespace up::dist {

struct GradientSyncConfig {
  int64_t bucket_bytes = int64_t{1} << 20;  // 1 MiB: the first-bucket size of PyTorch DDP
  bool overlap = true;  // false: start every bucket in finish() (the no-overlap baseline)
  std::chrono::microseconds progress_interval{100};  // 0: progress from the hooks only
};

// What the ranks agreed on in finish(): identical on every rank.
struct SyncAgreement {
  std::vector<int> ranks_with_non_finite_loss;      // from finish()'s local_loss argument
  std::vector<int> ranks_with_non_finite_gradient;  // local gradients before the reduction
  bool reduced_gradient_finite = true;              // the scaled SUM written back
  bool all_finite() const {
    return ranks_with_non_finite_loss.empty() && ranks_with_non_finite_gradient.empty() &&
           reduced_gradient_finite;
  }
};

struct GradientSyncStats {
  int buckets = 0;
  int started_during_backward = 0;  // buckets whose all-reduce began inside a gradient_ready hook
  int completed_before_finish = 0;  // buckets already reduced when finish() was entered
  int late_buckets = 0;             // re-reduced because a gradient arrived after its start
  int64_t reduced_bytes = 0;
  double finish_seconds = 0.0;      // time finish() blocked the step: the exposed communication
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
  // scale <= 0 means 1 / world size.
  SyncAgreement finish(float local_loss, float scale = 0.0f);

  const BucketPlan& plan() const { return plan_; }
  const GradientSyncStats& stats() const { return stats_; }  // of the last finished step

 private:
  struct BucketState {
    std::vector<float> buffer;  // (numel) packed gradients, reduced in place
    int waiting = 0;            // parameters of the bucket still expected to report ready
    bool started = false;
    bool late = false;
    bool local_finite = true;   // the packed local gradients were all finite
    Request request;
  };

  void on_gradient_ready(int id);
  void rebuild_plan();
  void reset_step_state();
  void start_ready_buckets();  // in index order, while the next bucket is ready
  void start_bucket(int index);
  void pack(int index);
  bool unpack(int index, float scale);  // returns whether the written values are all finite
  void test_outstanding();
  void relearn_expected_arrivals();
  std::vector<int32_t> agree_on_status(float local_loss);
  SyncAgreement finish_alone(float local_loss, float scale, std::chrono::steady_clock::time_point t0);

  const Communicator& comm_;
  ParameterStore& store_;
  GradientSyncConfig config_;
  BucketPlan plan_;
  std::vector<bool> frozen_at_plan_;    // (store.count()) frozen flags the plan was built from
  std::vector<BucketState> state_;      // (buckets)
  std::vector<int> expected_arrivals_;  // (store.count()) gradient_ready calls per step
  std::vector<int> arrivals_;           // (store.count()) this step's calls so far
  bool learning_arrivals_ = true;
  bool in_backward_ = false;
  int next_to_start_ = 0;
  GradientSyncStats stats_;
  ProgressThread progress_;
};

}  // namespace up::dist
