#include "core/simulation/scenario/trajectory.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up::sim {

Pose PlannedTrajectory::at(double time_from_now) const {
  if (poses.empty()) throw std::invalid_argument("PlannedTrajectory: no poses");
  const double t = std::clamp(time_from_now, 0.0, duration());
  const size_t i = std::min(static_cast<size_t>(t / interval), poses.size() - 1);
  if (i + 1 >= poses.size()) return poses.back();
  const double w = t / interval - static_cast<double>(i);
  const Pose& a = poses[i];
  const Pose& b = poses[i + 1];
  return {a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), wrap_angle(a.heading + w * wrap_angle(b.heading - a.heading))};
}

void validate_plan(const PlannedTrajectory& plan, double min_duration) {
  if (!(plan.interval > 0.0) || !std::isfinite(plan.interval))
    throw std::invalid_argument("plan: interval must be a positive number, got " + std::to_string(plan.interval));
  const size_t needed = static_cast<size_t>(std::ceil(min_duration / plan.interval - 1e-9)) + 1;
  if (plan.poses.size() < needed)
    throw std::invalid_argument("plan: " + std::to_string(plan.poses.size()) + " poses cover " +
                                std::to_string(plan.duration()) + " s, need " + std::to_string(needed) + " poses (" +
                                std::to_string(min_duration) + " s)");
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    const Pose& p = plan.poses[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.heading))
      throw std::invalid_argument("plan: pose " + std::to_string(k) + " is not finite (x " + std::to_string(p.x) +
                                  ", y " + std::to_string(p.y) + ", heading " + std::to_string(p.heading) + ")");
  }
}

}  // namespace up::sim
