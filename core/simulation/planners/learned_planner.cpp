#include "core/simulation/planners/learned_planner.h"

#include "core/geometry/angle.h"

#include <cmath>

namespace up::sim {

PlannedTrajectory LearnedPlanner::plan(const PlannerInput& input) {
  return plan_in_world_frame(source_.plan(input).outputs.plan, input.now().ego.rear_axle);
}

PlannedTrajectory plan_in_world_frame(const Tensor& plan, const Pose& now) {
  const int64_t steps = plan.numel() / 3;
  const double cos_h = std::cos(now.heading), sin_h = std::sin(now.heading);
  PlannedTrajectory trajectory;
  trajectory.interval = 0.1;
  trajectory.poses.reserve(static_cast<size_t>(steps + 1));
  trajectory.poses.push_back(now);
  const float* row = plan.data();
  for (int64_t k = 0; k < steps; ++k, row += 3) {
    const double x = row[0], y = row[1];
    trajectory.poses.push_back(
        {now.x + cos_h * x - sin_h * y, now.y + sin_h * x + cos_h * y, wrap_angle(now.heading + row[2])});
  }
  return trajectory;
}

}  // namespace up::sim
