#include "dist/bucket_reducer.h"

#include "dist/nonblocking_reducer.h"
#include "dist/thread_reducer.h"

namespace up::dist {

std::unique_ptr<BucketReducer> make_bucket_reducer(const Communicator& comm, ReductionEngine engine,
                                                   std::chrono::microseconds progress_interval) {
  if (engine == ReductionEngine::kNonblocking) return std::make_unique<NonblockingReducer>(comm, progress_interval);
  return std::make_unique<ThreadReducer>(comm);
}

}  // namespace up::dist
