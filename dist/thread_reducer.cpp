#include "dist/thread_reducer.h"

#include <limits>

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
  channel_->allreduce(gradients, ReduceOp::sum);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --in_flight_;
    ++completed_;
  }
  work_done_.notify_all();  // wait_for() waits on single buckets
  return true;
}

void ThreadReducer::wait_for(int count) {
  auto done = [this, count] { return completed_ >= count || in_flight_ == 0; };
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (done()) return;
    }
    if (!reduce_next()) break;  // nothing queued: the last ones are being reduced by the thread
  }
  std::unique_lock<std::mutex> lock(mutex_);
  work_done_.wait(lock, done);
}

void ThreadReducer::wait_all() {
  wait_for(std::numeric_limits<int>::max());
  std::lock_guard<std::mutex> lock(mutex_);
  completed_ = 0;
}

void ThreadReducer::loop() {
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
    }
    reduce_next();  // false when the caller took the bucket first
  }
}

}  // namespace up::dist
