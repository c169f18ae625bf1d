// The planner interface of the closed-loop simulator: once per scenario initialize(), then at every
// 0.1 s step plan() returns a trajectory of rear-axle poses starting now, at least 8 s long.
#pragma once

#include "core/simulation/scenario/simulation_log.h"

#include <memory>
#include <string>

namespace up::sim {

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual void initialize(const Scenario& scenario) = 0;
  virtual PlannedTrajectory plan(const PlannerInput& input) = 0;
};

// "log_replay", "idm" or "pdm_closed"; throws naming the known planners otherwise.
std::unique_ptr<Planner> make_rule_based_planner(const std::string& name);

}  // namespace up::sim
