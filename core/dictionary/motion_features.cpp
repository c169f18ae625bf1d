#include "core/dictionary/motion_features.h"

#include <algorithm>

namespace up {

MotionFeatures compute_motion_features(const float* history, const MotionFeatureConfig& config) {
  constexpr int kSpeed = 3, kYawRate = 4;
  auto speed = [&](int t) { return static_cast<double>(history[t * kHistoryFeatures + kSpeed]); };
  auto yaw_rate = [&](int t) { return static_cast<double>(history[t * kHistoryFeatures + kYawRate]); };

  double sum_acceleration = 0, sum_speed = 0, sum_curvature = 0, sum_yaw_rate = 0, sum_angular = 0;
  for (int t = 0; t < kHistorySteps; ++t) {
    const double v = speed(t), w = yaw_rate(t);
    sum_speed += v;
    sum_yaw_rate += w;
    const double curvature = w / std::max(v, config.min_speed_for_curvature);
    sum_curvature += std::clamp(curvature, -config.max_curvature, config.max_curvature);
    if (t + 1 < kHistorySteps) {
      const double acceleration = (speed(t + 1) - v) / config.step_seconds;
      sum_acceleration += std::clamp(acceleration, -config.max_acceleration, config.max_acceleration);
      sum_angular += (yaw_rate(t + 1) - w) / config.step_seconds;
    }
  }
  constexpr double kSteps = kHistorySteps, kDifferences = kHistorySteps - 1;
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
