#include "core/simulation/agents/idm_agents.h"

#include "core/simulation/scenario/path_lead.h"

#include <algorithm>
#include <cmath>

namespace up::sim {

ObservedAgent IdmAgents::Driven::observed() const {
  const Pose p = lane_path.path().pose_at(s);
  return {
      track, AgentType::kVehicle, {p, length, width}, {velocity * std::cos(p.heading), velocity * std::sin(p.heading)}};
}

IdmAgents::IdmAgents(const Scenario& scenario, const EgoState& ego_at_start, const IdmAgentsConfig& config)
    : scenario_(scenario), config_(config), frame_(scenario.start_frame()) {
  for (size_t i = 0; i < scenario.agents.size(); ++i) {
    const AgentTrack& track = scenario.agents[i];
    const AgentState& now = track.states[static_cast<size_t>(frame_)];
    const bool near = norm(now.box.center.position() - ego_at_start.rear_axle.position()) <= config.radius;
    if (track.type != AgentType::kVehicle || track.lane_path.empty() || !now.present || !near) {
      replayed_.push_back(static_cast<int>(i));
      continue;
    }
    LanePath lane_path(scenario.map, track.lane_path);
    const double s = lane_path.path().project(now.box.center.position()).s;
    driven_.push_back({track.id, std::move(lane_path), s, norm(now.velocity), now.box.length, now.box.width});
  }
}

std::vector<ObservedAgent> IdmAgents::observe() const {
  std::vector<ObservedAgent> agents;
  for (const Driven& d : driven_) agents.push_back(d.observed());
  for (int i : replayed_) {
    const AgentTrack& track = scenario_.agents[static_cast<size_t>(i)];
    const AgentState& state = track.states[static_cast<size_t>(frame_)];
    if (state.present) agents.push_back({track.id, track.type, state.box, state.velocity});
  }
  return agents;
}

void IdmAgents::step(const EgoState& ego, const VehicleParameters& vehicle, int next_frame) {
  const double dt = scenario_.dt;
  const std::vector<ObservedAgent> current = observe();
  std::vector<PathObstacle> obstacles;
  const OrientedBox ego_footprint = ego_box(ego.rear_axle, vehicle);
  obstacles.push_back({ego_footprint,
                       {ego.velocity * std::cos(ego.rear_axle.heading), ego.velocity * std::sin(ego.rear_axle.heading)},
                       -1});
  for (const ObservedAgent& a : current) obstacles.push_back({a.box, a.velocity, a.id});
  const std::vector<TrafficLight>* lights =
      scenario_.traffic_lights.empty() ? nullptr : &scenario_.traffic_lights[static_cast<size_t>(frame_)];

  std::vector<double> accelerations(driven_.size());
  for (size_t i = 0; i < driven_.size(); ++i) {
    const Driven& d = driven_[i];
    std::vector<PathObstacle> relevant;
    for (const PathObstacle& o : obstacles)
      if (o.id != d.track) relevant.push_back(o);
    // Red lights: a stop line at the start of each red lane on the path.
    for (size_t k = 0; lights && k < d.lane_path.lanes().size(); ++k) {
      const Lane& lane = scenario_.map.lane(d.lane_path.lanes()[k]);
      if (lane.traffic_light >= 0 && (*lights)[static_cast<size_t>(lane.traffic_light)] == TrafficLight::kRed)
        relevant.push_back({stop_line_box(d.lane_path.path(), d.lane_path.lane_start(k), lane.width), {}, -2});
    }
    const Corridor corridor{&d.lane_path.path(), d.s + 0.5 * d.length, 0.5 * d.width, 60.0};
    const Lead lead = find_lead(corridor, relevant);
    const double gap = lead.found ? lead.gap : d.lane_path.path().length() - corridor.front_s;
    IdmParameters idm = config_.idm;
    const double limit = scenario_.map.lane(d.lane_path.lanes()[d.lane_path.lane_index_at(d.s)]).speed_limit;
    if (limit > 0.0) idm.target_velocity = limit;
    accelerations[i] = idm_acceleration(d.velocity, gap, lead.found ? lead.velocity : 0.0, idm);
  }
  // Forward Euler, all agents from the same snapshot.
  for (size_t i = 0; i < driven_.size(); ++i) {
    Driven& d = driven_[i];
    d.s += dt * d.velocity;
    d.velocity = std::max(0.0, d.velocity + dt * accelerations[i]);
  }
  frame_ = next_frame;
}

}  // namespace up::sim
