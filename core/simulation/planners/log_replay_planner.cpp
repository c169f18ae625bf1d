#include "core/simulation/planners/log_replay_planner.h"

#include <algorithm>

namespace up::sim {

PlannedTrajectory LogReplayPlanner::plan(const PlannerInput& input) {
  const Scenario& scenario = input.scenario;
  PlannedTrajectory plan;
  plan.interval = scenario.dt;
  const int last = std::min(input.frame + 80, scenario.num_frames() - 1);
  for (int k = input.frame; k <= last; ++k) plan.poses.push_back(scenario.expert[static_cast<size_t>(k)].rear_axle);
  return plan;
}

}  // namespace up::sim
