#include "core/motion_type.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

std::string_view motion_type_name(MotionType type) {
  switch (type) {
    case MotionType::kStationary: return "Stationary";
    case MotionType::kForward: return "Forward";
    case MotionType::kLeftTurn: return "Left Turn";
    case MotionType::kRightTurn: return "Right Turn";
  }
  return "?";
}

namespace {
// Successive headings almost always differ by less than pi, where std::remainder returns its
// argument unchanged; skipping the call there gives the same bits at a fraction of the cost.
double wrap(double a) { return std::abs(a) <= M_PI ? a : std::remainder(a, 2.0 * M_PI); }
}  // namespace

MotionType classify_motion(std::span<const float> poses, int stride, double dt, const MotionThresholds& t) {
  if (stride < 3 || poses.size() < static_cast<size_t>(2 * stride) || poses.size() % static_cast<size_t>(stride) != 0)
    throw std::invalid_argument("classify_motion: need at least 2 poses of (x, y, psi)");
  const size_t n = poses.size() / static_cast<size_t>(stride);
  double speed_sum = 0, yaw_rate_sum = 0, curvature_sum = 0, heading_change = 0;
  for (size_t k = 1; k < n; ++k) {
    const float* a = poses.data() + (k - 1) * static_cast<size_t>(stride);
    const float* b = a + stride;
    const double v = std::hypot(b[0] - a[0], b[1] - a[1]) / dt;
    const double dpsi = wrap(static_cast<double>(b[2]) - a[2]);
    const double omega = dpsi / dt;
    speed_sum += v;
    yaw_rate_sum += omega;
    curvature_sum += omega / std::max(v, 0.1);
    heading_change += dpsi;
  }
  const double steps = static_cast<double>(n - 1);
  const double mean_speed = speed_sum / steps, mean_yaw_rate = yaw_rate_sum / steps, mean_curvature = curvature_sum / steps;
  if (mean_speed < t.stationary_speed) return MotionType::kStationary;
  if (heading_change > t.turn_heading || (mean_yaw_rate > t.turn_yaw_rate && mean_curvature > t.turn_curvature))
    return MotionType::kLeftTurn;
  if (heading_change < -t.turn_heading || (mean_yaw_rate < -t.turn_yaw_rate && mean_curvature < -t.turn_curvature))
    return MotionType::kRightTurn;
  return MotionType::kForward;
}

}  // namespace up
