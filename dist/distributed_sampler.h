// DistributedSampler: which samples each rank reads in an epoch (the PyTorch contract).
//
// Every rank draws the same permutation of [0, dataset_size) from Rng(seed + epoch), so epochs
// differ and ranks agree without talking. To give every rank the same number of samples (and so
// the same number of steps: a rank with one step fewer would leave the others waiting in an
// all-reduce), the permutation is either padded by repeating its first indices up to
// ceil(N / world) * world, or, with drop_last, cut to floor(N / world) * world. Rank r then takes
// positions r, r + world, r + 2 world, ...: disjoint subsets that together cover the epoch.
//
// Padding duplicates a few samples; evaluation should count a sample once by using
// is_padding() (PyTorch issue 25162) or drop_last.
#pragma once

#include <cstdint>
#include <vector>

namespace up::dist {

struct DistributedSamplerConfig {
  int64_t dataset_size = 0;
  int world_size = 1;
  int rank = 0;
  uint64_t seed = 0;
  bool shuffle = true;
  bool drop_last = false;
};

class DistributedSampler {
 public:
  explicit DistributedSampler(DistributedSamplerConfig config);

  int64_t samples_per_rank() const { return samples_per_rank_; }
  // Steps per epoch at `batch` samples per rank; the last partial batch counts (same on every rank).
  int64_t steps_per_epoch(int64_t batch) const;
  // This rank's sample indices for `epoch`, in reading order: (samples_per_rank()).
  std::vector<int64_t> indices(int64_t epoch) const;
  // True when position i of indices() repeats a sample only to pad the epoch.
  bool is_padding(int64_t i) const;

 private:
  DistributedSamplerConfig config_;
  int64_t samples_per_rank_ = 0;
};

}  // namespace up::dist
