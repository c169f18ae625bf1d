// A progress thread for non-blocking collectives.
//
// Open MPI 4.1 advances an MPI_Iallreduce only inside MPI calls ("OMPI progress: no" in
// ompi_info), and both ranks must be inside one for a message exchange to move. Polling from
// the gradient_ready hooks alone stalls whenever the ranks' hooks are not aligned in time, or a
// layer's backward is long. While active, this thread calls Communicator::drive_progress()
// every interval, so reductions complete while backward computes. It is idle (blocked on a
// condition variable) between steps, and never touches the requests themselves.
#pragma once

#include "dist/communicator.h"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace up::dist {

class ProgressThread {
 public:
  // interval 0, a single-process world or MPI without MPI_THREAD_MULTIPLE: no thread at all.
  ProgressThread(const Communicator& comm, std::chrono::microseconds interval);
  ~ProgressThread();
  ProgressThread(const ProgressThread&) = delete;
  ProgressThread& operator=(const ProgressThread&) = delete;

  void set_active(bool active);  // cheap when unchanged
  bool running() const { return thread_.joinable(); }
  long polls() const;          // drive_progress() calls so far (for measurements)
  double cpu_seconds() const;  // the thread's CPU time after its last poll

 private:
  void loop();

  const Communicator& comm_;
  std::chrono::microseconds interval_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool active_ = false;
  bool stopping_ = false;
  long polls_ = 0;
  double cpu_seconds_ = 0.0;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace up::dist
