// The planner interface of the closed-loop simulator: once per scenario initialize(), then at every
// 0.1 s step plan() returns a trajectory of rear-axle poses starting now, at least 8 s long.
#pragma once

#include "core/simulation/scenario/simulation_log.h"

#include <memory>
#include <string>
#include <vector>

namespace up::sim {

// A planning step on which a planner could not use its own method and fell back to a simpler one
// (the planning stack: to the raw network plan), and why.
struct PlannerFallback {
  int step = 0;        // planning step of the scenario, 0 at t0
  std::string reason;  // e.g. "off_route", "no_predictions"
};

// Since the last initialize(): the planning steps and those that fell back.
struct PlannerFallbacks {
  int planning_steps = 0;
  std::vector<PlannerFallback> fallbacks;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual void initialize(const Scenario& scenario) = 0;
  virtual PlannedTrajectory plan(const PlannerInput& input) = 0;
  // Planners without a fallback report no planning steps.
  virtual PlannerFallbacks fallbacks() const { return {}; }
};

// "log_replay", "idm" or "pdm_closed"; throws naming the known planners otherwise.
std::unique_ptr<Planner> make_rule_based_planner(const std::string& name);

}  // namespace up::sim
