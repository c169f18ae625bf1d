// Which training examples a rank sees at each step: the DistributedSampler contract
// (distributed.md §7.6). Epoch e's order is a permutation of [0, n) seeded by (seed, e),
// identical on every rank; step s of the epoch takes the global batch
// perm[s*B, (s+1)*B), of which rank r takes the r-th contiguous slice of B/world examples.
// The incomplete last batch is dropped, so every rank runs the same number of steps.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace up::phases {

class EpochSampler {
 public:
  // Throws std::invalid_argument when batch_size is not a multiple of world_size or is larger
  // than the training set.
  EpochSampler(int64_t examples, int64_t batch_size, int rank, int world_size, uint64_t seed);

  int64_t steps_per_epoch() const { return examples_ / batch_size_; }
  int64_t local_batch() const { return batch_size_ / world_size_; }
  void start_epoch(int64_t epoch);  // draws that epoch's permutation
  // This rank's examples of step `position` (0 <= position < steps_per_epoch()) of the epoch.
  std::span<const int64_t> local_indices(int64_t position) const;

 private:
  int64_t examples_, batch_size_;
  int rank_, world_size_;
  uint64_t seed_;
  std::vector<int64_t> permutation_;  // (examples) the current epoch's order
};

}  // namespace up::phases
