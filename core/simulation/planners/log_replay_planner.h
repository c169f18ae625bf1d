// The expert as a planner: returns the logged ego poses from now on (nuPlan's LogFuturePlanner).
// The ego still moves through the tracker and bicycle, so it scores close to, not exactly, 100.
#pragma once

#include "core/simulation/planners/planner.h"

namespace up::sim {

class LogReplayPlanner final : public Planner {
 public:
  std::string name() const override { return "log_replay"; }
  void initialize(const Scenario&) override {}
  PlannedTrajectory plan(const PlannerInput& input) override;
};

}  // namespace up::sim
