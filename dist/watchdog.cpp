#include "dist/watchdog.h"

#include <cstdio>
#include <stdexcept>

namespace up::dist {

StepWatchdog::StepWatchdog(const Communicator& comm, double timeout_seconds, double grace_fraction)
    : comm_(comm), timeout_(timeout_seconds), grace_(timeout_seconds * grace_fraction) {
  if (timeout_seconds < 0.0 || grace_fraction < 0.0)
    throw std::invalid_argument("StepWatchdog: timeout and grace must not be negative");
  if (enabled()) thread_ = std::thread([this] { watch(); });
}

StepWatchdog::~StepWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void StepWatchdog::arm(int64_t step) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = true;
    step_ = step;
    phase_ = "compute";
    waiting_on_peers_ = false;
    armed_at_ = Clock::now();
  }
  changed_.notify_all();
}

void StepWatchdog::set_phase(const char* phase, bool waiting_on_peers) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    phase_ = phase;
    waiting_on_peers_ = waiting_on_peers;
  }
  changed_.notify_all();
}

void StepWatchdog::disarm() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = false;
    phase_ = "idle";
  }
  changed_.notify_all();
}

StepWatchdog::Clock::time_point StepWatchdog::deadline_locked() const {
  auto budget = timeout_ + (waiting_on_peers_ ? grace_ : std::chrono::duration<double>(0));
  return armed_at_ + std::chrono::duration_cast<Clock::duration>(budget);
}

void StepWatchdog::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (!armed_) {
      changed_.wait(lock);
      continue;
    }
    const Clock::time_point deadline = deadline_locked();
    if (Clock::now() < deadline) {
      changed_.wait_until(lock, deadline);
      continue;
    }
    char message[256];
    std::snprintf(message, sizeof message,
                  "uniplanner watchdog: rank %d step %lld exceeded %.3g s (phase: %s%s); aborting the job",
                  comm_.rank(), static_cast<long long>(step_), timeout_.count(), phase_,
                  waiting_on_peers_ ? ", waiting on other ranks" : "");
    comm_.abort(kAbortCode, message);
  }
}

}  // namespace up::dist
