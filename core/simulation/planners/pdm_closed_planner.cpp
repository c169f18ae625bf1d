#include "core/simulation/planners/pdm_closed_planner.h"

#include "core/simulation/metrics/collision_metrics.h"
#include "core/simulation/metrics/comfort_metric.h"
#include "core/simulation/metrics/map_metrics.h"
#include "core/simulation/planners/planner_obstacles.h"

#include <algorithm>
#include <cmath>

namespace up::sim {
namespace {

constexpr double kDt = 0.1;

// Obstacles at step t (0..steps) under constant velocity; static ones (red lights) stay put.
std::vector<std::vector<PathObstacle>> constant_velocity_forecast(const std::vector<PathObstacle>& now, int steps) {
  std::vector<std::vector<PathObstacle>> forecast(static_cast<size_t>(steps + 1), now);
  for (int t = 1; t <= steps; ++t)
    for (PathObstacle& o : forecast[static_cast<size_t>(t)]) {
      o.box.center.x += t * kDt * o.velocity.x;
      o.box.center.y += t * kDt * o.velocity.y;
    }
  return forecast;
}

std::vector<ObservedAgent> as_agents(const std::vector<PathObstacle>& obstacles) {
  std::vector<ObservedAgent> agents;
  for (const PathObstacle& o : obstacles)
    if (o.id >= 0) agents.push_back({o.id, o.type, o.box, o.velocity});  // red lights are not collided with
  return agents;
}

}  // namespace

void PdmClosedPlanner::initialize(const Scenario& scenario) {
  centerline_.emplace(route_lane_path(scenario));
  paths_.clear();
  for (double offset : config_.lateral_offsets)
    paths_.push_back(offset == 0.0 ? centerline_->path() : centerline_->path().offset(offset));
}

std::vector<double> PdmClosedPlanner::roll_out(double x0, double v0, double target_velocity,
                                               const std::vector<std::vector<CorridorHit>>& hits) const {
  IdmParameters idm = config_.idm;
  idm.target_velocity = target_velocity;
  std::vector<double> x(static_cast<size_t>(config_.output_steps + 1));
  x[0] = x0;
  double v = v0, a = 0.0;
  for (int t = 0; t < config_.output_steps; ++t) {
    if (t % 2 == 0) {
      const double front = x[static_cast<size_t>(t)] + vehicle_.front_length;
      const Lead lead = nearest_ahead(hits[static_cast<size_t>(t / 2)], front);
      const double gap = lead.found ? lead.gap : paths_.front().length() - front;
      a = idm_acceleration(v, gap, lead.found ? lead.velocity : 0.0, idm);
    }
    x[static_cast<size_t>(t + 1)] = x[static_cast<size_t>(t)] + kDt * v;
    v += kDt * a;
  }
  return x;
}

SimulationLog PdmClosedPlanner::simulate(const std::vector<Pose>& poses, const EgoState& start,
                                         const std::vector<std::vector<PathObstacle>>& forecast) const {
  const LqrConfig& lqr = controller_.lqr;
  const FittedProfiles profiles = fit_velocity_and_curvature(poses, kDt, lqr.jerk_penalty, lqr.curvature_rate_penalty);
  const size_t last = profiles.velocity.size() - 1;
  SimulationLog log;
  EgoState state = start;
  for (size_t i = 0; i < poses.size(); ++i) {
    log.frames.push_back({state, as_agents(forecast[i]), {}});
    if (i + 1 == poses.size()) break;
    const double v_ref = profiles.velocity[std::min(i + static_cast<size_t>(lqr.horizon), last)];
    const std::vector<double> curvature(profiles.curvature.begin() + static_cast<std::ptrdiff_t>(std::min(i, last)),
                                        profiles.curvature.end());
    const ControlCommand command = lqr_command(state, poses[i], v_ref, curvature, vehicle_, lqr);
    state = propagate_bicycle(state, command, kDt, vehicle_, controller_.bicycle);
  }
  return log;
}

void PdmClosedPlanner::score(const Scenario& scenario) {
  const TtcConfig ttc_config{0.95, 0.3, 0.9};
  std::vector<double> progress(proposals_.size()), multiplier(proposals_.size());
  std::vector<double> ttc(proposals_.size()), comfort(proposals_.size());
  for (size_t k = 0; k < proposals_.size(); ++k) {
    Proposal& p = proposals_[k];
    const std::vector<Collision> collisions = find_collisions(p.simulated, scenario.map, vehicle_);
    for (const Collision& c : collisions)
      if (c.at_fault && p.collision_time < 0.0) p.collision_time = c.frame * kDt;
    multiplier[k] = at_fault_collision_score(collisions) *
                    drivable_area_score(max_drivable_area_violation(p.simulated, scenario.map, vehicle_)) *
                    driving_direction_score(max_backward_progress(p.simulated, scenario.map, vehicle_, kDt));
    const Polyline& centre = paths_.front();
    const auto s_of = [&](const SimulationFrame& f) {
      return centre.project(center_pose(f.ego.rear_axle, vehicle_).position()).s;
    };
    progress[k] = std::max(0.0, s_of(p.simulated.frames.back()) - s_of(p.simulated.frames.front())) * multiplier[k];
    ttc[k] = ttc_score(time_to_collision(p.simulated, scenario.map, vehicle_, collisions, ttc_config), ttc_config);
    comfort[k] = comfort_score(comfort_signals(p.simulated, vehicle_, kDt));
  }
  const double best_progress = *std::max_element(progress.begin(), progress.end());
  for (size_t k = 0; k < proposals_.size(); ++k) {
    const double normalised = best_progress > 0.1 ? progress[k] / best_progress : (multiplier[k] > 0.0 ? 1.0 : 0.0);
    proposals_[k].score = multiplier[k] * (5.0 * normalised + 5.0 * ttc[k] + 2.0 * comfort[k]) / 12.0;
  }
}

PlannedTrajectory PdmClosedPlanner::emergency_brake(const EgoState& ego) const {
  const double v = ego.velocity, a = ego.acceleration;
  const double c = v > 0.2 ? 1.1 * (v + std::clamp(-10.0 * v, -4.05, 2.40)) : std::clamp(-4.0 * v - a, -4.05, 2.40);
  const Pose centre = center_pose(ego.rear_axle, vehicle_);
  PlannedTrajectory plan;
  plan.interval = kDt;
  for (int i = 0; i <= config_.output_steps; ++i) {
    const double d = c * kDt * i;
    plan.poses.push_back(rear_axle_pose(
        {centre.x + d * std::cos(centre.heading), centre.y + d * std::sin(centre.heading), centre.heading}, vehicle_));
  }
  return plan;
}

PlannedTrajectory PdmClosedPlanner::plan(const PlannerInput& input) {
  const SimulationFrame& now = input.now();
  const EgoState& ego = now.ego;
  const Pose centre = center_pose(ego.rear_axle, vehicle_);
  std::vector<PathObstacle> obstacles = nearby_obstacles(now, centre.position(), config_.map_radius);
  add_red_light_stop_lines(input.scenario.map, *centerline_, now.lights, obstacles);
  const auto forecast = constant_velocity_forecast(obstacles, config_.output_steps);

  const double route_s = centerline_->path().project(ego.rear_axle.position()).s;
  const double lane_limit =
      input.scenario.map.lane(centerline_->lanes()[centerline_->lane_index_at(route_s)]).speed_limit;
  const double speed_limit = lane_limit > 0.0 ? lane_limit : config_.fallback_speed_limit;
  const double max_target =
      speed_limit * *std::max_element(config_.speed_fractions.begin(), config_.speed_fractions.end());

  proposals_.clear();
  for (size_t p = 0; p < paths_.size(); ++p) {
    const Polyline& path = paths_[p];
    const double x0 = path.project(ego.rear_axle.position()).s;
    // Corridor tables at even steps, shared by the five policies on this path.
    std::vector<std::vector<CorridorHit>> hits;
    for (int t = 0; t <= config_.output_steps; t += 2)
      hits.push_back(corridor_hits(path, x0, x0 + max_target * 8.0 + 10.0, 0.5 * vehicle_.width,
                                   forecast[static_cast<size_t>(t)]));
    for (double fraction : config_.speed_fractions) {
      Proposal proposal;
      proposal.path = p;
      proposal.target_velocity = fraction * speed_limit;
      proposal.x = roll_out(x0, ego.velocity, proposal.target_velocity, hits);
      std::vector<Pose> poses;
      for (int t = 0; t <= config_.proposal_steps; ++t)
        poses.push_back(path.pose_at(proposal.x[static_cast<size_t>(t)]));
      proposal.simulated = simulate(poses, ego, forecast);
      proposals_.push_back(std::move(proposal));
    }
  }
  score(input.scenario);
  size_t best = 0;
  for (size_t k = 1; k < proposals_.size(); ++k)
    if (proposals_[k].score > proposals_[best].score) best = k;
  const Proposal& chosen = proposals_[best];
  if (chosen.collision_time >= 0.0 && chosen.collision_time <= config_.emergency_time &&
      ego.velocity <= config_.emergency_speed)
    return emergency_brake(ego);
  PlannedTrajectory plan;
  plan.interval = kDt;
  for (double x : chosen.x) plan.poses.push_back(paths_[chosen.path].pose_at(x));
  return plan;
}

}  // namespace up::sim
