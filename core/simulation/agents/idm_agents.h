// nuPlan's reactive agents (ref/gameformer.md §6.4): every vehicle that has a lane path in the log is
// driven by IDM along it from its t0 state; its lead is the nearest of the ego, the other agents
// and red-light stop lines in its corridor. Pedestrians, static objects and vehicles without a
// lane path are log-replayed.
#pragma once

#include "core/simulation/agents/idm_policy.h"
#include "core/simulation/scenario/lane_path.h"
#include "core/simulation/scenario/simulation_log.h"

#include <vector>

namespace up::sim {

struct IdmAgentsConfig {
  IdmParameters idm{};    // nuPlan: v0 10, s0 1, T 1.5, a 1, b 2, delta 4
  double radius = 100.0;  // m around the ego at t0; vehicles further away stay on log replay
};

class IdmAgents {
 public:
  IdmAgents(const Scenario& scenario, const EgoState& ego_at_start, const IdmAgentsConfig& config = {});

  // The agents at the current frame (IDM-driven and replayed), as the planner observes them.
  std::vector<ObservedAgent> observe() const;
  // Advances the IDM agents by dt against `ego` (the ego state at the current frame) and moves the
  // replayed ones to log frame `next_frame`.
  void step(const EgoState& ego, const VehicleParameters& vehicle, int next_frame);

 private:
  struct Driven {
    int track = 0;
    LanePath lane_path;
    double s = 0.0;         // centre arc length
    double velocity = 0.0;  // along the path
    double length = 0.0, width = 0.0;
    ObservedAgent observed() const;
  };
  const Scenario& scenario_;
  IdmAgentsConfig config_;
  std::vector<Driven> driven_;
  std::vector<int> replayed_;  // track indices
  int frame_ = 0;              // current log frame
};

}  // namespace up::sim
