#include "core/simulation/scenario/world_scenario.h"

#include <algorithm>
#include <cmath>

namespace up::sim {
namespace {

AgentType agent_type(const world::AgentTrack& track) {
  switch (track.type) {
    case world::AgentType::kPedestrian: return AgentType::kPedestrian;
    case world::AgentType::kBicycle: return AgentType::kBicycle;
    case world::AgentType::kVehicle: break;
  }
  const bool parked = std::all_of(track.lanes.begin(), track.lanes.end(), [](int lane) { return lane < 0; });
  return parked ? AgentType::kStaticObject : AgentType::kVehicle;
}

AgentState agent_state(const world::AgentState& s, const world::AgentTrack& track) {
  return {{{s.x, s.y, s.heading}, track.length, track.width}, {s.vx, s.vy}, s.valid};
}

// The logged box centre as the Pacifica's rear-axle state: speed, longitudinal acceleration and
// yaw rate from the log, the steering angle of a bicycle model driving that yaw rate.
EgoState expert_state(const world::AgentState& s, const VehicleParameters& vehicle) {
  EgoState e;
  e.rear_axle = rear_axle_pose({s.x, s.y, s.heading}, vehicle);
  e.velocity = std::hypot(s.vx, s.vy);
  e.acceleration = s.ax * std::cos(s.heading) + s.ay * std::sin(s.heading);
  e.yaw_rate = s.yaw_rate;
  e.steering_angle = e.velocity > 0.1 ? std::atan(vehicle.wheel_base * e.yaw_rate / e.velocity) : 0.0;
  return e;
}

TrafficLight traffic_light(world::LightState state) {
  switch (state) {
    case world::LightState::kRed: return TrafficLight::kRed;
    case world::LightState::kYellow: return TrafficLight::kYellow;
    case world::LightState::kGreen:
    case world::LightState::kUnknown: break;
  }
  return TrafficLight::kGreen;
}

}  // namespace

Scenario scenario_from_world(const world::FoundScenario& found, const std::string& name, const std::string& type,
                             uint64_t seed, const VehicleParameters& ego_vehicle) {
  const world::WorldLog& log = found.world.log;
  if (log.ego < 0) throw std::invalid_argument("scenario " + name + ": the world log has no ego");
  Scenario scenario;
  scenario.name = name;
  scenario.type = type;
  scenario.seed = seed;
  scenario.dt = log.dt;
  scenario.start_time_s = log.start_time_s;
  scenario.history_frames = world::kClosedLoopHistoryFrames;
  scenario.simulation_steps = world::kClosedLoopSimulatedSteps;
  scenario.map = RoadMap(log.map, found.world.layout.lane_width);
  scenario.route_lanes = found.route_lanes;
  const world::AgentTrack& ego = log.tracks[static_cast<size_t>(log.ego)];
  for (const world::AgentState& s : ego.states) scenario.expert.push_back(expert_state(s, ego_vehicle));
  for (const world::AgentTrack& track : log.tracks) {
    if (&track == &ego) continue;
    AgentTrack agent{track.id, agent_type(track), {}, {}};
    for (const world::AgentState& s : track.states) agent.states.push_back(agent_state(s, track));
    if (agent.type == AgentType::kVehicle) agent.lane_path = world::lane_chain(log.map, track, scenario.start_frame());
    scenario.agents.push_back(std::move(agent));
  }
  if (!log.map.signals.empty())
    for (int f = 0; f < scenario.num_frames(); ++f) {
      std::vector<TrafficLight>& lights = scenario.traffic_lights.emplace_back();
      for (const world::TrafficSignal& signal : log.map.signals)
        lights.push_back(traffic_light(signal.state_at(log.start_time_s + f * log.dt)));
    }
  validate_scenario(scenario);
  return scenario;
}

}  // namespace up::sim
