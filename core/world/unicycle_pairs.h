// Synthetic Waymo-style and Lyft-style trajectory pairs from a kinematic unicycle, for the
// dictionary's tests, `build-dict --synthetic-pairs` and `query-dict`'s synthetic queries (the
// synthetic world's own pairs are world::generate_pairs, core/world/synthetic_dataset.h): a
// kinematic unicycle with a speed profile and an optional turn, 100 steps at 10 Hz, cut at step
// 19 into a TrajectoryPair in the agent's frame at t0. Pair i depends only on (seed, i), so any
// rank can generate any share of the pairs and the set does not depend on the split.
//
// The first round(waymo_fraction · N) pairs are Waymo-style, the rest Lyft-style; each source
// draws its motion (stationary / forward / left / right) with the proportions of paper Table 1.
#pragma once

#include "core/data/trajectory_pair.h"

#include <cstdint>
#include <vector>

namespace up {

struct SyntheticPairConfig {
  int64_t total_pairs = 0;
  uint64_t seed = 1;
  double waymo_fraction = 705341.0 / (705341.0 + 2493369.0);  // Table 1 totals
};

TrajectoryPair generate_synthetic_pair(const SyntheticPairConfig& config, int64_t index);
// Pairs 0 .. total_pairs-1.
std::vector<TrajectoryPair> generate_synthetic_pairs(const SyntheticPairConfig& config);

}  // namespace up
