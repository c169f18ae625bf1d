#include "core/simulation/planners/planner_obstacles.h"

namespace up::sim {

std::vector<PathObstacle> nearby_obstacles(const SimulationFrame& frame, Vec2 ego_center, double radius) {
  std::vector<PathObstacle> obstacles;
  for (const ObservedAgent& a : frame.agents)
    if (norm(a.box.center.position() - ego_center) <= radius) obstacles.push_back({a.box, a.velocity, a.id, a.type});
  return obstacles;
}

void add_red_light_stop_lines(const RoadMap& map, const LanePath& route, const std::vector<TrafficLight>& lights,
                              std::vector<PathObstacle>& obstacles) {
  for (size_t k = 0; k < route.lanes().size(); ++k) {
    const Lane& lane = map.lane(route.lanes()[k]);
    if (lane.traffic_light >= 0 && static_cast<size_t>(lane.traffic_light) < lights.size() &&
        lights[static_cast<size_t>(lane.traffic_light)] == TrafficLight::kRed)
      obstacles.push_back({stop_line_box(route.path(), route.lane_start(k), lane.width),
                           {},
                           -1000 - lane.id,
                           AgentType::kStaticObject});
  }
}

LanePath route_lane_path(const Scenario& scenario) { return LanePath(scenario.map, scenario.route_lanes); }

}  // namespace up::sim
