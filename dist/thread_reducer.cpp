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

void ThreadReducer::wait_for(int count) {
  if (!thread_.joinable()) {  // no thread: reduce here, in order
    while (completed_ < count && !queue_.empty()) {
      channel_->allreduce(queue_.front(), ReduceOp::sum);
      queue_.pop_front();
      --in_flight_;
      ++completed_;
    }
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  work_done_.wait(lock, [this, count] { return completed_ >= count || in_flight_ == 0; });
}

void ThreadReducer::wait_all() {
  wait_for(std::numeric_limits<int>::max());
  std::lock_guard<std::mutex> lock(mutex_);
  completed_ = 0;
}

void ThreadReducer::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    work_ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left
    const std::span<float> gradients = queue_.front();
    queue_.pop_front();
    lock.unlock();
    channel_->allreduce(gradients, ReduceOp::sum);
    lock.lock();
    --in_flight_;
    ++completed_;
    work_done_.notify_all();  // wait_for() waits on single buckets
  }
}

}  // namespace up::dist
