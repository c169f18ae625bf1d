#include "core/simulation/planners/idm_planner.h"

#include "core/simulation/planners/planner_obstacles.h"

#include <algorithm>
#include <cmath>

namespace up::sim {

void IdmPlanner::initialize(const Scenario& scenario) {
  route_.emplace(route_lane_path(scenario));
  target_velocity_.reset();
}

PlannedTrajectory IdmPlanner::plan(const PlannerInput& input) {
  const SimulationFrame& now = input.now();
  const Pose center = center_pose(now.ego.rear_axle, vehicle_);
  const Polyline& path = route_->path();
  if (!target_velocity_) {
    const double limit = input.scenario.map.lane(route_->lanes().front()).speed_limit;
    target_velocity_ = std::max(limit > 0.0 ? limit : config_.idm.target_velocity, now.ego.velocity);
  }
  IdmParameters idm = config_.idm;
  idm.target_velocity = *target_velocity_;

  std::vector<PathObstacle> obstacles = nearby_obstacles(now, center.position(), config_.occupancy_radius);
  add_red_light_stop_lines(input.scenario.map, *route_, now.lights, obstacles);

  PlannedTrajectory plan;
  plan.interval = config_.step;
  double x = path.project(center.position()).s;
  double v = std::max(0.0, now.ego.velocity);
  plan.poses.push_back(rear_axle_pose(path.pose_at(x), vehicle_));
  for (int k = 0; k < config_.steps; ++k) {
    const Corridor corridor{&path, x + 0.5 * vehicle_.length(), 0.5 * vehicle_.width, idm.target_velocity * 8.0};
    const Lead lead = find_lead(corridor, obstacles);
    const double gap = lead.found ? lead.gap : path.length() - corridor.front_s;
    const double a = idm_acceleration(v, gap, lead.found ? lead.velocity : 0.0, idm);
    x += config_.step * v;
    v = std::max(0.0, v + config_.step * a);
    plan.poses.push_back(rear_axle_pose(path.pose_at(x), vehicle_));
  }
  return plan;
}

}  // namespace up::sim
