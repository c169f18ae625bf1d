#include "launch/sync_benchmark.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace up::launch {

namespace {
using Clock = std::chrono::steady_clock;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

void report_backward(const ParameterStore& store) {
  for (int id = store.count() - 1; id >= 0; --id)
    if (!store.is_frozen(id)) store.gradient_ready(id);
}
}  // namespace

SyncBandwidth measure_sync_bandwidth(const dist::Communicator& comm, ParameterStore& store,
                                     dist::GradientSyncConfig config, int rounds) {
  if (rounds < 1) throw std::invalid_argument("measure_sync_bandwidth: rounds must be >= 1");
  dist::GradientSync sync(comm, store, config);
  std::vector<float> raw(static_cast<size_t>(store.trainable_numel()), 1.0f);  // (trainable numel)
  std::vector<double> trainer_times, raw_times;
  for (int round = -1; round < rounds; ++round) {  // round -1 warms up and learns the hooks
    comm.barrier();
    store.zero_grad();
    auto start = Clock::now();
    sync.begin_backward();
    report_backward(store);
    sync.finish(0.0f);
    if (round >= 0) trainer_times.push_back(seconds_since(start));
    std::fill(raw.begin(), raw.end(), 1.0f);
    comm.barrier();
    start = Clock::now();
    comm.allreduce(std::span<float>(raw), dist::ReduceOp::kSum);
    if (round >= 0) raw_times.push_back(seconds_since(start));
  }
  SyncBandwidth result;
  result.bytes = store.trainable_numel() * static_cast<int64_t>(sizeof(float));
  result.buckets = static_cast<int>(sync.plan().buckets.size());
  result.trainer_seconds = median(trainer_times);
  result.raw_seconds = median(raw_times);
  return result;
}

}  // namespace up::launch
