#include "core/simulation/scenario/scenario.h"

#include <stdexcept>

namespace up::sim {

const char* agent_type_name(AgentType type) {
  switch (type) {
    case AgentType::kVehicle: return "vehicle";
    case AgentType::kPedestrian: return "pedestrian";
    case AgentType::kBicycle: return "bicycle";
    case AgentType::kStaticObject: return "static_object";
  }
  return "unknown";
}

void validate_scenario(const Scenario& scenario) {
  const std::string where = "scenario " + scenario.name + ": ";
  const auto fail = [&](const std::string& what) { throw std::invalid_argument(where + what); };
  const int frames = scenario.num_frames();
  if (scenario.history_frames < 0 || scenario.simulation_steps <= 0)
    fail("history_frames and simulation_steps must be >= 0 and > 0");
  if (frames < scenario.end_frame() + 1)
    fail("expert has " + std::to_string(frames) + " frames, needs at least " +
         std::to_string(scenario.end_frame() + 1));
  for (const AgentTrack& agent : scenario.agents) {
    if (static_cast<int>(agent.states.size()) != frames)
      fail("agent " + std::to_string(agent.id) + " has " + std::to_string(agent.states.size()) + " states, expected " +
           std::to_string(frames));
    for (int lane : agent.lane_path) scenario.map.lane(lane);
  }
  if (scenario.route_lanes.empty()) fail("route_lanes is empty");
  for (size_t i = 0; i < scenario.route_lanes.size(); ++i) {
    const Lane& lane = scenario.map.lane(scenario.route_lanes[i]);
    if (i + 1 < scenario.route_lanes.size()) {
      bool linked = false;
      for (int next : lane.successors) linked = linked || next == scenario.route_lanes[i + 1];
      if (!linked)
        fail("route lane " + std::to_string(lane.id) + " is not followed by its successor " +
             std::to_string(scenario.route_lanes[i + 1]));
    }
  }
  if (!scenario.traffic_lights.empty() && static_cast<int>(scenario.traffic_lights.size()) != frames)
    fail("traffic_lights has " + std::to_string(scenario.traffic_lights.size()) + " frames, expected " +
         std::to_string(frames));
}

Polyline route_path(const Scenario& scenario) {
  std::vector<Vec2> points;
  for (int id : scenario.route_lanes)
    for (const Vec2& p : scenario.map.lane(id).baseline.points())
      if (points.empty() || norm(p - points.back()) > 1e-6) points.push_back(p);
  return Polyline(std::move(points));
}

}  // namespace up::sim
