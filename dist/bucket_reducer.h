// How GradientSync gets a bucket summed over ranks without blocking backward: an interface with
// two engines, chosen by GradientSyncConfig::engine.
//
//   reduction_thread  (default) one background thread per process runs a blocking MPI_Allreduce
//                     of each bucket, in FIFO order, on its own duplicate communicator (the
//                     Horovod design). Progress is inherent: the thread is inside MPI.
//                     dist/thread_reducer.h
//   nonblocking       MPI_Iallreduce per bucket, advanced by MPI_Test from the hooks and a
//                     polling progress thread (Open MPI 4.1's libnbc). dist/nonblocking_reducer.h
//
// Both start buckets in the order they are given and reduce in place; start() order is the
// same on every rank (GradientSync guarantees it), so collectives always pair up.
#pragma once

#include "dist/communicator.h"

#include <chrono>
#include <memory>
#include <span>

namespace up::dist {

enum class ReductionEngine { kReductionThread, kNonblocking };

class BucketReducer {
 public:
  virtual ~BucketReducer() = default;
  // Starts the in-place SUM of `gradients`; they must not be touched until wait_all() returns.
  virtual void start(std::span<float> gradients) = 0;
  // start() for a bucket the caller hands over just before its wait_all(): the caller has nothing
  // else to do, so the reduction-thread engine leaves it to wait_all(), which reduces it on the
  // caller's thread after the buckets started before it (no thread wake-up on either side).
  virtual void start_before_wait(std::span<float> gradients) { start(gradients); }
  // Lets pending reductions advance (called from the gradient_ready hooks); cheap.
  virtual void poll() = 0;
  // Buckets whose reduction has completed since the last wait_all().
  virtual int completed() = 0;
  // Blocks until every started bucket is reduced.
  virtual void wait_all() = 0;
  // CPU seconds the engine's own thread (reduction or progress thread) has used since it started,
  // up to its last finished reduction or poll; 0 when the engine runs no thread.
  virtual double helper_cpu_seconds() const = 0;
};

std::unique_ptr<BucketReducer> make_bucket_reducer(const Communicator& comm, ReductionEngine engine,
                                                   std::chrono::microseconds progress_interval);

}  // namespace up::dist
