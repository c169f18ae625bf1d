// The step watchdog: turns a hang into a job that ends, with a message naming the rank and step.
//
// A background thread watches the current step. arm(step) starts the clock; when the step is
// still armed after timeout seconds, the thread prints
//   "uniplanner watchdog: rank R step S exceeded T s (phase: P); aborting the job"
// and calls MPI_Abort, which ends every rank (Open MPI 4.1 has no ULFM, so ending the job and
// resuming from a checkpoint is the recovery). While a rank is waiting on its peers
// (set_phase(..., waiting_on_peers = true)) its deadline is extended by grace_fraction * timeout,
// so the rank that is actually stuck fires first and names itself.
//
// A timeout of 0 disables the watchdog (no thread is started).
#pragma once

#include "dist/communicator.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace up::dist {

class StepWatchdog {
 public:
  StepWatchdog(const Communicator& comm, double timeout_seconds, double grace_fraction = 0.25);
  ~StepWatchdog();
  StepWatchdog(const StepWatchdog&) = delete;
  StepWatchdog& operator=(const StepWatchdog&) = delete;

  void arm(int64_t step);
  void set_phase(const char* phase, bool waiting_on_peers);  // a string literal
  void disarm();
  bool enabled() const { return timeout_.count() > 0; }

  static constexpr int kAbortCode = 70;  // the MPI_Abort error code (EX_SOFTWARE)

 private:
  using Clock = std::chrono::steady_clock;
  void watch();
  Clock::time_point deadline_locked() const;

  const Communicator& comm_;
  std::chrono::duration<double> timeout_;
  std::chrono::duration<double> grace_;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool armed_ = false;
  bool stopping_ = false;
  int64_t step_ = 0;
  const char* phase_ = "idle";
  bool waiting_on_peers_ = false;
  Clock::time_point armed_at_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace up::dist
