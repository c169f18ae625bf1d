// The expert as a plan source: a "network" whose plan is the expert's own logged future (the next
// 80 logged rear-axle poses, in the ego frame of the simulated now) and whose predictions of the
// neighbours are their logged futures, one mode each. With it the planning stack can be checked in
// closed loop against log replay without a trained network (tests/unit/core/simulation/planners/).
#pragma once

#include "core/simulation/planners/plan_source.h"
#include "core/simulation/planners/planner_observation.h"

#include <optional>
#include <vector>

namespace up::sim {

class ExpertPlanSource final : public PlanSource {
 public:
  void initialize(const Scenario& scenario) override;
  SourcePlan plan(const PlannerInput& input) override;

 private:
  std::optional<ObservationBuilder> observations_;
  std::vector<SimulationFrame> log_;  // (num_frames,) the scenario's logged frames
};

}  // namespace up::sim
