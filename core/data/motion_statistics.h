// Per-dataset motion statistics of trajectory pairs (paper Fig. 1, Fig. 2, Table 1): the motion
// type distribution of histories (and futures), the history → future transition matrix, and the
// share of the most frequent transitions.
#pragma once

#include "core/data/motion_type.h"
#include "core/data/trajectory_pair.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace up {

struct MotionTransition {
  MotionType from = MotionType::kStationary;
  MotionType to = MotionType::kStationary;
  int64_t count = 0;
  double share = 0;  // of all pairs of the dataset
};

struct MotionStatistics {
  std::string dataset;
  int64_t pairs = 0;
  std::array<int64_t, kMotionTypes> history{};                                // by history type
  std::array<int64_t, kMotionTypes> future{};                                 // by future type
  std::array<std::array<int64_t, kMotionTypes>, kMotionTypes> transitions{};  // [history][future]

  void add(const TrajectoryPair& pair, const MotionThresholds& thresholds);
  // The same from the (20, 5) history and (80, 3) future of a pair held elsewhere (a shard record).
  void add(const float* history_poses, const float* future_poses, const MotionThresholds& thresholds);
  double history_share(MotionType type) const;
  std::vector<MotionTransition> top_transitions(int k) const;  // by count, ties in type order
  double top_share(int k) const;                               // summed share of the top k
};

}  // namespace up
