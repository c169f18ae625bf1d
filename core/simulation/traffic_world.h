// Makes a scenario's log by simulating a small world: the expert ego and every agent vehicle
// drive along their paths with IDM against each other, pedestrians, red lights and scripted stops;
// pedestrians walk straight lines at set times. Actor 0 is the ego; its drive becomes the expert.
#pragma once

#include "core/simulation/idm_policy.h"
#include "core/simulation/scenario.h"

#include <optional>
#include <vector>

namespace up::sim {

struct VehicleActor {
  Polyline path;                   // the centre's path
  std::vector<int> lanes;          // lanes along it (the agent's lane_path; route for the ego)
  std::vector<std::pair<double, int>> stop_lines;  // (arc length, traffic light) to obey
  double s = 0.0;                  // start arc length of the centre
  double velocity = 0.0;
  double length = 4.8, width = 2.0;
  IdmParameters idm{10.0, 2.0, 1.5, 1.5, 2.5, 4.0};
  // A scripted hold: an invisible wall at arc length hold_s until time hold_until (s from log start).
  std::optional<double> hold_s;
  double hold_until = 0.0;
};

struct PedestrianActor {
  Vec2 from, to;
  double speed = 1.3;
  double start_time = 0.0;  // s from the log start
};

struct WorldSpec {
  Scenario scenario;  // name, type, seed, map, route_lanes, traffic_lights filled in; logs are added
  std::vector<VehicleActor> vehicles;  // [0] = ego
  std::vector<PedestrianActor> pedestrians;
  std::vector<OrientedBox> static_objects;
  int num_frames = 251;  // 2 s history + 15 s + 8 s for the last plan
};

// Runs the world and returns the scenario with expert and agent logs.
Scenario simulate_world(WorldSpec spec, const VehicleParameters& ego_vehicle = {});

// A lane chain's baseline and the stop lines of its signalised lanes.
VehicleActor actor_on_lanes(const RoadMap& map, const std::vector<int>& lanes, Vec2 start, double velocity);

}  // namespace up::sim
