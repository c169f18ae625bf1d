// The reduction-thread engine of dist/bucket_reducer.h: a background thread that takes buckets
// from a FIFO queue and runs a blocking MPI_Allreduce(SUM, in place) on each, on a duplicate
// communicator (so it never pairs with the training thread's own collectives). The blocking
// Allreduce uses Open MPI's tuned algorithms, and progress needs no polling.
// Without MPI_THREAD_MULTIPLE the queue is reduced on the caller's thread in wait_all().
// Open MPI's blocking collectives poll while they wait for the other ranks, so a thread inside
// MPI_Allreduce on a rank that is ahead spins on the core its training thread computes on (up to
// 38 ms of CPU per 0.4 s step was measured here). The reduction thread therefore first waits for
// every rank with an MPI_Ibarrier that it tests between short sleeps, and enters the blocking
// all-reduce only when every rank is there. A training thread that reduces a bucket itself (in
// finish, where it has nothing else to do) issues the same barrier, since collectives pair by
// issue order, but tests it without sleeping.
// A caller that waits (wait_all) does not sleep while buckets are still queued: it
// takes the next one and reduces it itself. Taking a bucket and issuing its collective happen
// under one lock (issue_mutex_), so each rank issues the collectives in FIFO order whichever
// thread issues them, and a waiting step never pays a thread wake-up (milliseconds on a loaded
// machine) before its communication starts. Once a caller has started waiting, the thread takes
// no new bucket until wait_all(): the caller reduces the rest itself, so the buckets of one
// finish() do not pass the issue lock back and forth (a wake-up at every hand-over). A bucket
// given with start_before_wait() does not wake the thread at all and marks the caller as waiting
// at once: the thread cannot take it in the moment before wait_all() begins.
#pragma once

#include "dist/bucket_reducer.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace up::dist {

class ThreadReducer final : public BucketReducer {
 public:
  explicit ThreadReducer(const Communicator& comm);
  ~ThreadReducer() override;

  void start(std::span<float> gradients) override;
  void start_before_wait(std::span<float> gradients) override;
  void poll() override {}
  int completed() override;
  void wait_all() override;
  double helper_cpu_seconds() const override { return thread_cpu_seconds_.load(); }

 private:
  void loop();
  bool reduce_next();  // takes the oldest queued bucket and reduces it; false when none is queued
  // MPI_Ibarrier on the channel, tested until complete; naps between tests when `nap`.
  void wait_until_every_rank_arrives(bool nap);

  std::unique_ptr<Communicator> channel_;  // the duplicate the thread reduces on
  std::mutex issue_mutex_;                 // held while a bucket is taken from the queue and reduced
  std::mutex mutex_;                       // guards the members below
  std::condition_variable work_ready_, work_done_;
  std::deque<std::span<float>> queue_;  // started, not yet taken by the thread
  int in_flight_ = 0;                   // started and not yet reduced
  int completed_ = 0;
  bool stopping_ = false;
  bool caller_draining_ = false;                 // set while wait_all() runs: the thread stands by
  std::atomic<double> thread_cpu_seconds_{0.0};  // the thread's CPU time after its last bucket
  std::thread thread_;                           // last: started once the members above exist
};

}  // namespace up::dist
