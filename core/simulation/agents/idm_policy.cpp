#include "core/simulation/agents/idm_policy.h"

#include <algorithm>
#include <cmath>

namespace up::sim {

double idm_acceleration(double velocity, double gap, double lead_velocity, const IdmParameters& p) {
  const double desired_gap = p.min_gap + velocity * p.headway_time +
                             velocity * (velocity - lead_velocity) / (2.0 * std::sqrt(p.accel_max * p.decel_max));
  const double s = std::max(gap, p.min_gap);
  const double v0 = std::max(p.target_velocity, 1e-3);
  const double free_term = std::pow(std::max(velocity, 0.0) / v0, p.exponent);
  const double accel = p.accel_max * (1.0 - free_term - (desired_gap / s) * (desired_gap / s));
  return std::clamp(accel, -p.decel_max, p.accel_max);
}

}  // namespace up::sim
