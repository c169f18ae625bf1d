#include "core/simulation/planners/stack_planner.h"

#include "core/simulation/planners/learned_planner.h"
#include "core/simulation/planning_stack/plan_refinement.h"

#include <stdexcept>

namespace up::sim {

StackPlanner::StackPlanner(std::unique_ptr<PlanSource> source) : source_(std::move(source)) {
  if (!source_) throw std::invalid_argument("StackPlanner: no plan source");
}

void StackPlanner::initialize(const Scenario& scenario) {
  fallbacks_ = {};  // first: a scenario whose initialisation throws reports none of the last one's
  paths_.reset();
  source_->initialize(scenario);
  paths_.emplace(scenario);
}

StackPlanner::StackStep StackPlanner::stacked_plan(const SourcePlan& source, const SimulationFrame& now) const {
  if (!source.outputs.plan.all_finite()) return {{}, "network_plan_not_finite"};
  if (source.outputs.levels.empty()) return {{}, "no_predictions"};
  const RoutePath path = paths_->plan(now);
  if (!path.reference) return {{}, path_failure_name(path.failure)};
  PlanRefinement refined;
  try {
    refined = refine_plan(*path.reference, source.outputs, source.scene);
  } catch (const std::invalid_argument& e) {
    return {{}, std::string("refinement_input: ") + e.what()};
  }
  if (!refined.plan.all_finite()) return {{}, "refined_plan_not_finite"};
  return {std::move(refined.plan), refined.speeds.solve_failed ? "solve_failed_best_iterate_kept" : ""};
}

PlannedTrajectory StackPlanner::plan(const PlannerInput& input) {
  if (!paths_) throw std::logic_error("StackPlanner: plan() before initialize()");
  const SourcePlan source = source_->plan(input);
  ++fallbacks_.planning_steps;
  const StackStep stacked = stacked_plan(source, input.now());
  if (!stacked.reason.empty())
    fallbacks_.fallbacks.push_back({input.frame - input.scenario.start_frame(), stacked.reason});
  return plan_in_world_frame(stacked.plan.empty() ? source.outputs.plan : stacked.plan, input.now().ego.rear_axle);
}

}  // namespace up::sim
