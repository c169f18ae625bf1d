#include "core/dictionary/motion_features.h"

#include <algorithm>

namespace up {

MotionFeatures compute_motion_features(const float* history, const MotionFeatureConfig& config) {
  constexpr int kSpeed = 3, kYawRate = 4, kSteps = kHistorySteps, kDifferences = kHistorySteps - 1;
  // Per-step terms side by side (the divisions vectorise), then summed in step order as ever.
  double v[kSteps], w[kSteps], curvature[kSteps], acceleration[kDifferences], angular[kDifferences];
  for (int t = 0; t < kSteps; ++t) {
    v[t] = history[t * kHistoryFeatures + kSpeed];
    w[t] = history[t * kHistoryFeatures + kYawRate];
  }
  for (int t = 0; t < kSteps; ++t)
    curvature[t] =
        std::clamp(w[t] / std::max(v[t], config.min_speed_for_curvature), -config.max_curvature, config.max_curvature);
  for (int t = 0; t < kDifferences; ++t) {
    acceleration[t] =
        std::clamp((v[t + 1] - v[t]) / config.step_seconds, -config.max_acceleration, config.max_acceleration);
    angular[t] = (w[t + 1] - w[t]) / config.step_seconds;
  }
  double sum_acceleration = 0, sum_speed = 0, sum_curvature = 0, sum_yaw_rate = 0, sum_angular = 0;
  for (int t = 0; t < kSteps; ++t) {
    sum_speed += v[t];
    sum_yaw_rate += w[t];
    sum_curvature += curvature[t];
    if (t < kDifferences) sum_acceleration += acceleration[t], sum_angular += angular[t];
  }
  return {static_cast<float>(sum_acceleration / kDifferences), static_cast<float>(sum_speed / kSteps),
          static_cast<float>(sum_curvature / kSteps), static_cast<float>(sum_yaw_rate / kSteps),
          static_cast<float>(sum_angular / kDifferences)};
}

Tensor compute_motion_features(const Tensor& histories, const MotionFeatureConfig& config) {
  check_shape(histories, {-1, kHistorySteps, kHistoryFeatures}, "compute_motion_features", "histories");
  const int64_t n = histories.dim(0);
  Tensor features({n, kMotionFeatures});
  for (int64_t i = 0; i < n; ++i) {
    const MotionFeatures f = compute_motion_features(histories.data() + i * kHistorySteps * kHistoryFeatures, config);
    std::copy(f.begin(), f.end(), features.data() + i * kMotionFeatures);
  }
  return features;
}

}  // namespace up
