#include "dist/progress_thread.h"

#include "dist/thread_cpu_time.h"

namespace up::dist {

ProgressThread::ProgressThread(const Communicator& comm, std::chrono::microseconds interval)
    : comm_(comm), interval_(interval) {
  if (interval_.count() > 0 && comm_.uses_mpi() && comm_.size() > 1 && comm_.thread_multiple())
    thread_ = std::thread([this] { loop(); });
}

ProgressThread::~ProgressThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ProgressThread::set_active(bool active) {
  if (!running()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (active_ == active) return;
    active_ = active;
  }
  changed_.notify_all();
}

double ProgressThread::cpu_seconds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cpu_seconds_;
}

long ProgressThread::polls() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return polls_;
}

void ProgressThread::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (!active_) {
      changed_.wait(lock);
      continue;
    }
    ++polls_;
    lock.unlock();
    comm_.drive_progress();
    const double cpu = this_thread_cpu_seconds();
    lock.lock();
    cpu_seconds_ = cpu;
    changed_.wait_for(lock, interval_);
  }
}

}  // namespace up::dist
