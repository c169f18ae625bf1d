// The network with GameFormer-Planner's planning stack ("uniplanner"; ref/gameformer_planner_loop.md
// §1): at each step the plan source (the network, or the expert for checks) gives its plan and
// predictions; the route path planner gives the reference path (planning_stack/route_path_planner.h);
// the plan refinement moves the plan onto it and re-times it against the predicted neighbours
// (planning_stack/plan_refinement.h); the refined (80, 3) ego-frame plan becomes world poses as the
// raw network's does (learned_planner.h). When a step cannot be planned so — off the route by more
// than 5 m, no path, a non-finite plan, outputs without the predictions the stack needs — the raw
// plan is used and the step is recorded as a fallback (fallbacks()). A failed linear solve keeps
// the refinement's best iterate, as GameFormer-Planner (Theseus) does, and is recorded too.
#pragma once

#include "core/simulation/planners/plan_source.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/planning_stack/route_path_planner.h"

#include <memory>
#include <optional>

namespace up::sim {

class StackPlanner final : public Planner {
 public:
  explicit StackPlanner(std::unique_ptr<PlanSource> source);
  std::string name() const override { return "uniplanner"; }
  void initialize(const Scenario& scenario) override;
  PlannedTrajectory plan(const PlannerInput& input) override;
  PlannerFallbacks fallbacks() const override { return fallbacks_; }

 private:
  struct StackStep {
    Tensor plan;         // the refined plan (1, 80, 3); empty: the step falls back to the raw plan
    std::string reason;  // why it fell back; a failed solve keeps the best iterate (GF) and says so here
  };
  StackStep stacked_plan(const SourcePlan& source, const SimulationFrame& now) const;
  std::unique_ptr<PlanSource> source_;
  std::optional<RoutePathPlanner> paths_;
  PlannerFallbacks fallbacks_;
};

}  // namespace up::sim
