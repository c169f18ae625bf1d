#include "core/data/motion_statistics.h"

#include <algorithm>

namespace up {

void MotionStatistics::add(const TrajectoryPair& pair, const MotionThresholds& thresholds) {
  add(pair.history.data(), pair.future.data(), thresholds);
}

void MotionStatistics::add(const float* history_poses, const float* future_poses, const MotionThresholds& thresholds) {
  const auto h = static_cast<size_t>(
      classify_motion({history_poses, kHistorySteps * kHistoryFeatures}, kHistoryFeatures, kStepSeconds, thresholds));
  const auto f = static_cast<size_t>(
      classify_motion({future_poses, kFutureSteps * kFutureFeatures}, kFutureFeatures, kStepSeconds, thresholds));
  ++pairs;
  ++history[h];
  ++future[f];
  ++transitions[h][f];
}

double MotionStatistics::history_share(MotionType type) const {
  return pairs == 0 ? 0.0 : static_cast<double>(history[static_cast<size_t>(type)]) / static_cast<double>(pairs);
}

std::vector<MotionTransition> MotionStatistics::top_transitions(int k) const {
  std::vector<MotionTransition> all;
  for (MotionType from : kAllMotionTypes)
    for (MotionType to : kAllMotionTypes) {
      const int64_t count = transitions[static_cast<size_t>(from)][static_cast<size_t>(to)];
      all.push_back({from, to, count, pairs == 0 ? 0.0 : static_cast<double>(count) / static_cast<double>(pairs)});
    }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.count > b.count; });
  all.resize(std::min(all.size(), static_cast<size_t>(std::max(k, 0))));
  return all;
}

double MotionStatistics::top_share(int k) const {
  double share = 0;
  for (const MotionTransition& t : top_transitions(k)) share += t.share;
  return share;
}

}  // namespace up
