// The reduction-thread engine of dist/bucket_reducer.h: a background thread that takes buckets
// from a FIFO queue and runs a blocking MPI_Allreduce(SUM, in place) on each, on a duplicate
// communicator (so it never pairs with the training thread's own collectives). The blocking
// Allreduce uses Open MPI's tuned algorithms, and progress needs no polling.
// Without MPI_THREAD_MULTIPLE the queue is reduced on the caller's thread in wait_all().
#pragma once

#include "dist/bucket_reducer.h"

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
  void poll() override {}
  int completed() override;
  void wait_for(int count) override;
  void wait_all() override;

 private:
  void loop();

  std::unique_ptr<Communicator> channel_;  // the duplicate the thread reduces on
  std::mutex mutex_;
  std::condition_variable work_ready_, work_done_;
  std::deque<std::span<float>> queue_;  // started, not yet taken by the thread
  int in_flight_ = 0;                    // started and not yet reduced
  int completed_ = 0;
  bool stopping_ = false;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace up::dist
