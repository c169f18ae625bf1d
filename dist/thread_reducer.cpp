#include "dist/thread_reducer.h"

#include "dist/thread_cpu_time.h"

#include <algorithm>
#include <chrono>

namespace up::dist {

ThreadReducer::ThreadReducer(const Communicator& comm) : channel_(comm.duplicate()) {
  if (channel_->thread_multiple()) thread_ = std::thread([this] { loop(); });
}

ThreadReducer::~ThreadReducer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ThreadReducer::start(std::span<float> gradients) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(gradients);
    ++in_flight_;
  }
  work_ready_.notify_one();
}

// Queued without waking the thread, which takes no new bucket from now on: wait_all() reduces it.
void ThreadReducer::start_before_wait(std::span<float> gradients) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(gradients);
  ++in_flight_;
  caller_draining_ = true;
}

int ThreadReducer::completed() {
  std::lock_guard<std::mutex> lock(mutex_);
  return completed_;
}

bool ThreadReducer::reduce_next() {
  std::lock_guard<std::mutex> issuing(issue_mutex_);
  std::span<float> gradients;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return false;
    gradients = queue_.front();
    queue_.pop_front();
  }
  const bool on_reduction_thread = std::this_thread::get_id() == thread_.get_id();
  wait_until_every_rank_arrives(/*nap=*/on_reduction_thread);
  channel_->allreduce(gradients, ReduceOp::kSum);
  if (on_reduction_thread) thread_cpu_seconds_ = this_thread_cpu_seconds();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --in_flight_;
    ++completed_;
  }
  work_done_.notify_all();
  return true;
}

void ThreadReducer::wait_until_every_rank_arrives(bool nap) {
  using Clock = std::chrono::steady_clock;
  // Ranks that are level meet within the spin. After it, naps double from 50 us to 0.5 ms: each
  // wake-up (an MPI_Test and a sleep) costs several us of CPU in this VM, and a rank that is
  // ahead may wait tens of ms. The bucket then starts at most 0.5 ms after the last rank came.
  constexpr auto spin = std::chrono::microseconds(200);
  constexpr auto longest_nap = std::chrono::microseconds(500);
  auto nap_length = std::chrono::microseconds(50);
  Request arrived = channel_->ibarrier();
  const Clock::time_point spin_until = Clock::now() + spin;
  while (!arrived.test()) {
    if (!nap || Clock::now() < spin_until) continue;
    std::this_thread::sleep_for(nap_length);
    nap_length = std::min(2 * nap_length, longest_nap);
  }
}

void ThreadReducer::wait_all() {
  auto done = [this] { return in_flight_ == 0; };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    caller_draining_ = true;
  }
  // Reduce what is still queued here instead of sleeping; the thread may still hold the last one.
  while (reduce_next()) continue;
  std::unique_lock<std::mutex> lock(mutex_);
  work_done_.wait(lock, done);
  completed_ = 0;
  caller_draining_ = false;
}

void ThreadReducer::loop() {
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_ready_.wait(lock, [this] { return stopping_ || (!queue_.empty() && !caller_draining_); });
      if (stopping_ && (queue_.empty() || caller_draining_)) return;
    }
    reduce_next();  // false when the caller took the bucket first
  }
}

}  // namespace up::dist
