// A batch of auxiliary trajectory pairs as tensors, the form GFTM and the dictionary consume:
//   history (N, 20, 5)  x, y, ψ, v, ω      future (N, 80, 3)  x, y, ψ      source (N,)
#pragma once

#include "core/data/trajectory_pair.h"
#include "core/tensor/tensor.h"

#include <span>
#include <vector>

namespace up {

struct PairBatch {
  Tensor history;                  // (N, 20, 5)
  Tensor future;                   // (N, 80, 3)
  std::vector<PairSource> source;  // (N,)

  int64_t size() const { return static_cast<int64_t>(source.size()); }
};

PairBatch stack_pairs(std::span<const TrajectoryPair> pairs);
TrajectoryPair pair_from_batch(const PairBatch& batch, int64_t i);
// Throws std::invalid_argument "<where>: pair i: <history|future> non-finite at flat index k".
void validate_pair(const TrajectoryPair& pair, std::string_view where);

}  // namespace up
