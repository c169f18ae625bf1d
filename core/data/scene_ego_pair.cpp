#include "core/data/scene_ego_pair.h"

#include <cmath>

namespace up {

TrajectoryPair ego_pair_from_scene(const Scene& scene) {
  TrajectoryPair pair;
  pair.source = PairSource::kNuplan;
  const float* past = scene.ego_agent_past.data();
  for (int k = 0; k < kHistorySteps; ++k) {
    const float* row = past + (k + 1) * kEgoPastFeatures;
    const float* before = row - kEgoPastFeatures;
    float* out = pair.history.data() + k * kHistoryFeatures;
    out[0] = row[ego_col::kX];
    out[1] = row[ego_col::kY];
    out[2] = row[ego_col::kHeading];
    out[3] = std::hypot(row[ego_col::kVx], row[ego_col::kVy]);
    out[4] = static_cast<float>(
        std::remainder(static_cast<double>(row[ego_col::kHeading]) - before[ego_col::kHeading], 2.0 * M_PI) /
        kStepSeconds);
  }
  std::copy(scene.ego_agent_future.data(), scene.ego_agent_future.data() + pair.future.size(), pair.future.begin());
  return pair;
}

}  // namespace up
