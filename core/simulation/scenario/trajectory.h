// A planned trajectory as a planner returns it: rear-axle poses at a fixed interval starting at
// the current time (poses[0] = now). nuPlan's LQR tracker only reads poses, re-estimating speed
// and curvature itself, so that is all a plan carries.
#pragma once

#include "core/simulation/scenario/geometry.h"

#include <string>
#include <vector>

namespace up::sim {

struct PlannedTrajectory {
  double interval = 0.1;    // s between poses
  std::vector<Pose> poses;  // (T + 1,) poses[k] at now + k * interval

  double duration() const { return poses.empty() ? 0.0 : interval * static_cast<double>(poses.size() - 1); }
  // Linear interpolation in time (heading along the shorter arc), clamped to [0, duration].
  Pose at(double time_from_now) const;
};

// Throws std::invalid_argument naming the first bad field when the plan is not finite, has
// fewer than ceil(min_duration / interval) + 1 poses, or a non-positive interval.
void validate_plan(const PlannedTrajectory& plan, double min_duration);

}  // namespace up::sim
