// The nonblocking engine of dist/bucket_reducer.h: MPI_Iallreduce per bucket (Open MPI 4.1's
// libnbc), advanced by poll() (an MPI_Test of the oldest request, from the gradient_ready hooks)
// and by a progress thread that polls MPI every progress_interval while buckets are in flight.
// Open MPI has no asynchronous progress of its own ("OMPI progress: no" in ompi_info). The
// reductions run on a duplicate communicator, like the reduction thread's.
#pragma once

#include "dist/bucket_reducer.h"
#include "dist/progress_thread.h"

#include <vector>

namespace up::dist {

class NonblockingReducer final : public BucketReducer {
 public:
  NonblockingReducer(const Communicator& comm, std::chrono::microseconds progress_interval);

  void start(std::span<float> gradients) override;
  void poll() override;
  int completed() override;
  void wait_all() override;
  double helper_cpu_seconds() const override { return progress_.cpu_seconds(); }

 private:
  std::unique_ptr<Communicator> channel_;  // a duplicate: never pairs with the caller's collectives
  std::vector<Request> requests_;          // in start order
  ProgressThread progress_;
};

}  // namespace up::dist
