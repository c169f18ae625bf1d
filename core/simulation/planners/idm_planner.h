// nuPlan's IDMPlanner (ref/baselines.md §2): along the route centreline, IDM speed (delta 4, a 1.0,
// b 3.0, s0 1, T 1.5) against the current boxes within 40 m (no prediction) and red lights;
// 16 steps of 0.5 s; target speed max(first lane's limit, current speed), set on the first call.
#pragma once

#include "core/simulation/agents/idm_policy.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/scenario/lane_path.h"

#include <optional>

namespace up::sim {

struct IdmPlannerConfig {
  IdmParameters idm{10.0, 1.0, 1.5, 1.0, 3.0, 4.0};
  double step = 0.5;               // s
  int steps = 16;                  // 8 s
  double occupancy_radius = 40.0;  // m
};

class IdmPlanner final : public Planner {
 public:
  explicit IdmPlanner(IdmPlannerConfig config = {}) : config_(config) {}
  std::string name() const override { return "idm"; }
  void initialize(const Scenario& scenario) override;
  PlannedTrajectory plan(const PlannerInput& input) override;

 private:
  IdmPlannerConfig config_;
  VehicleParameters vehicle_;
  std::optional<LanePath> route_;
  std::optional<double> target_velocity_;
};

}  // namespace up::sim
