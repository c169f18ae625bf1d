#include "phases/epoch_sampler.h"

#include "core/random.h"

#include <numeric>
#include <stdexcept>
#include <string>

namespace up::phases {

EpochSampler::EpochSampler(int64_t examples, int64_t batch_size, int rank, int world_size, uint64_t seed)
    : examples_(examples), batch_size_(batch_size), rank_(rank), world_size_(world_size), seed_(seed) {
  if (batch_size % world_size != 0)
    throw std::invalid_argument("batch size " + std::to_string(batch_size) + " is not a multiple of the " +
                                std::to_string(world_size) + " ranks");
  if (batch_size > examples)
    throw std::invalid_argument("batch size " + std::to_string(batch_size) + " is larger than the " +
                                std::to_string(examples) + " training examples");
}

void EpochSampler::start_epoch(int64_t epoch) {
  permutation_.resize(static_cast<size_t>(examples_));
  std::iota(permutation_.begin(), permutation_.end(), int64_t{0});
  Rng rng(seed_, static_cast<uint64_t>(epoch));
  for (int64_t i = examples_ - 1; i > 0; --i)  // Fisher-Yates
    std::swap(permutation_[static_cast<size_t>(i)], permutation_[rng.below(static_cast<uint64_t>(i + 1))]);
}

std::span<const int64_t> EpochSampler::local_indices(int64_t position) const {
  if (position < 0 || position >= steps_per_epoch()) throw std::out_of_range("EpochSampler: step out of range");
  const int64_t begin = position * batch_size_ + rank_ * local_batch();
  return std::span<const int64_t>(permutation_).subspan(static_cast<size_t>(begin), static_cast<size_t>(local_batch()));
}

}  // namespace up::phases
