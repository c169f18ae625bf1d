// What a closed-loop run records per 0.1 s step and what a planner is given: the ego state and the
// agents as observed (log-replayed or IDM-driven), plus the traffic lights.
#pragma once

#include "core/simulation/scenario/scenario.h"
#include "core/simulation/scenario/trajectory.h"

#include <string>
#include <vector>

namespace up::sim {

struct ObservedAgent {
  int id = 0;
  AgentType type = AgentType::kVehicle;
  OrientedBox box;
  Vec2 velocity;
  double speed() const { return norm(velocity); }
};

struct SimulationFrame {
  EgoState ego;
  std::vector<ObservedAgent> agents;
  std::vector<TrafficLight> lights;
};

struct SimulationLog {
  std::string scenario;
  std::string planner;
  std::vector<SimulationFrame> frames;   // (steps + 1,) frames[0] = t0
  std::vector<PlannedTrajectory> plans;  // (steps,) the plan returned at each step
};

// The observation for one planning call: static scenario facts (map, route; log replay alone may
// read the expert) and the frames simulated so far, history.back() = now. History before t0 is
// taken from the log.
struct PlannerInput {
  const Scenario& scenario;
  int frame;                                    // log frame index of "now"
  const std::vector<SimulationFrame>& history;  // (history_frames + step + 1,)
  const SimulationFrame& now() const { return history.back(); }
};

}  // namespace up::sim
