#include "dist/nonblocking_reducer.h"

namespace up::dist {

NonblockingReducer::NonblockingReducer(const Communicator& comm, std::chrono::microseconds progress_interval)
    : channel_(comm.duplicate()), progress_(*channel_, progress_interval) {}

void NonblockingReducer::start(std::span<float> gradients) {
  requests_.push_back(channel_->iallreduce(gradients, ReduceOp::kSum));
  progress_.set_active(true);
}

void NonblockingReducer::poll() {
  // One MPI_Test drives Open MPI's progress engine for every pending collective; testing the
  // oldest unfinished request is enough and keeps the hook cheap.
  for (Request& request : requests_) {
    if (request.done()) continue;
    request.test();
    return;
  }
}

int NonblockingReducer::completed() {
  int done = 0;
  for (Request& request : requests_) done += request.test() ? 1 : 0;
  return done;
}

void NonblockingReducer::wait_all() {
  for (Request& request : requests_) request.wait();
  requests_.clear();
  progress_.set_active(false);
}

}  // namespace up::dist
