// The learned UniPlanner planner without the planning stack ("uniplanner_raw"): the network's plan
// (network_plan_source.h) — rear-axle poses at now + 0.1 .. 8.0 s in the ego frame of now (rear
// axle, x forward) — turned into the simulator's world frame, with now's pose first. The planner
// with GameFormer-Planner's stack is stack_planner.h.
#pragma once

#include "core/simulation/planners/network_plan_source.h"
#include "core/simulation/planners/planner.h"

namespace up::sim {

class LearnedPlanner final : public Planner {
 public:
  // Throws std::invalid_argument when the network has HFTDN but no retriever is given.
  explicit LearnedPlanner(LearnedPlannerNetwork network) : source_(network) {}
  std::string name() const override { return "uniplanner_raw"; }
  void initialize(const Scenario& scenario) override { source_.initialize(scenario); }
  PlannedTrajectory plan(const PlannerInput& input) override;

 private:
  NetworkPlanSource source_;
};

// The plan (F, 3) in the frame of `now` (rear axle at the origin, x forward) as world poses,
// `now` first: (F + 1,) poses 0.1 s apart.
PlannedTrajectory plan_in_world_frame(const Tensor& plan, const Pose& now);

}  // namespace up::sim
