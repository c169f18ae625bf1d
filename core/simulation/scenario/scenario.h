// One closed-loop scenario: a map, the expert ego drive, every agent's logged track, the route and
// the traffic-light states, at 10 Hz (made from the synthetic world's logs: world_scenario.h). Frame index history_frames is t0 (the start of simulation);
// the log runs on past the simulated span so that log replay can always return an 8 s plan.
#pragma once

#include "core/simulation/scenario/road_map.h"
#include "core/simulation/scenario/vehicle.h"

#include <cstdint>
#include <string>
#include <vector>

namespace up::sim {

enum class AgentType { kVehicle, kPedestrian, kBicycle, kStaticObject };
const char* agent_type_name(AgentType type);

struct AgentState {
  OrientedBox box;       // centre pose, length, width
  Vec2 velocity;         // m/s, global frame
  bool present = false;  // absent frames are not observed
};

struct AgentTrack {
  int id = 0;
  AgentType type = AgentType::kVehicle;
  std::vector<AgentState> states;  // (num_frames,) one per log frame
  std::vector<int> lane_path;      // lanes the agent follows in the log (IDM agents drive along them)
};

enum class TrafficLight { kGreen, kYellow, kRed };  // agents and planners stop at red (nuPlan's IDM)

struct Scenario {
  std::string name;  // unique, e.g. "stopping_with_lead_0007"
  std::string type;  // nuPlan-style scenario type
  uint64_t seed = 0;
  double dt = 0.1;
  double start_time_s = 0.0;   // world time of frame 0: the map's signals are functions of it
  int history_frames = 20;     // frames before t0 (2 s)
  int simulation_steps = 150;  // 15 s
  RoadMap map;
  std::vector<EgoState> expert;  // (num_frames,) the logged ego drive
  std::vector<AgentTrack> agents;
  std::vector<int> route_lanes;  // connected lane chain along the expert's route (progress baseline)
  std::vector<std::vector<TrafficLight>> traffic_lights;  // (num_frames, map signals), empty without signals

  int num_frames() const { return static_cast<int>(expert.size()); }
  int start_frame() const { return history_frames; }
  int end_frame() const { return history_frames + simulation_steps; }  // last simulated frame, inclusive
};

// Checks the invariants the simulator relies on; throws std::invalid_argument naming the scenario
// and the field (e.g. "scenario stopping_with_lead_0003: agent 4 has 120 states, expected 251").
void validate_scenario(const Scenario& scenario);

// The route lanes' baselines joined into one path.
Polyline route_path(const Scenario& scenario);

}  // namespace up::sim
