// What the rule-based planners avoid: the observed agents within a radius of the ego centre, and a
// stop line at the start of every red lane on their route (nuPlan's red_light_<id> obstacles).
#pragma once

#include "core/simulation/scenario/lane_path.h"
#include "core/simulation/scenario/path_lead.h"
#include "core/simulation/scenario/simulation_log.h"

#include <vector>

namespace up::sim {

std::vector<PathObstacle> nearby_obstacles(const SimulationFrame& frame, Vec2 ego_center, double radius);
void add_red_light_stop_lines(const RoadMap& map, const LanePath& route, const std::vector<TrafficLight>& lights,
                              std::vector<PathObstacle>& obstacles);

// The route lanes as one path (the IDM planner's and PDM-Closed's centreline).
LanePath route_lane_path(const Scenario& scenario);

}  // namespace up::sim
