#include "dist/distributed_sampler.h"

#include "core/tensor/random.h"

#include <numeric>
#include <stdexcept>
#include <string>

namespace up::dist {

DistributedSampler::DistributedSampler(DistributedSamplerConfig config) : config_(config) {
  if (config_.world_size < 1 || config_.rank < 0 || config_.rank >= config_.world_size)
    throw std::invalid_argument("DistributedSampler: rank " + std::to_string(config_.rank) +
                                " is not in a world of size " + std::to_string(config_.world_size));
  if (config_.dataset_size < 0)
    throw std::invalid_argument("DistributedSampler: negative dataset_size " + std::to_string(config_.dataset_size));
  const int64_t world = config_.world_size;
  samples_per_rank_ = config_.drop_last ? config_.dataset_size / world : (config_.dataset_size + world - 1) / world;
  if (samples_per_rank_ == 0 && config_.dataset_size > 0)
    throw std::invalid_argument("DistributedSampler: drop_last with " + std::to_string(config_.dataset_size) +
                                " samples and " + std::to_string(world) + " ranks leaves every rank empty");
}

int64_t DistributedSampler::steps_per_epoch(int64_t batch) const {
  if (batch <= 0) throw std::invalid_argument("DistributedSampler: batch must be positive");
  return (samples_per_rank_ + batch - 1) / batch;
}

std::vector<int64_t> DistributedSampler::indices(int64_t epoch) const {
  std::vector<int64_t> order(static_cast<size_t>(config_.dataset_size));
  std::iota(order.begin(), order.end(), int64_t{0});
  if (config_.shuffle) {  // Fisher-Yates with the epoch's generator, identical on every rank
    Rng rng(config_.seed + static_cast<uint64_t>(epoch));
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  }
  std::vector<int64_t> mine(static_cast<size_t>(samples_per_rank_));
  const size_t n = order.size();
  for (int64_t k = 0; k < samples_per_rank_; ++k) {
    const size_t position = static_cast<size_t>(k * config_.world_size + config_.rank);
    mine[static_cast<size_t>(k)] = order[position % n];  // wraps into the first indices to pad
  }
  return mine;
}

bool DistributedSampler::is_padding(int64_t i) const {
  return i * config_.world_size + config_.rank >= config_.dataset_size;
}

}  // namespace up::dist
