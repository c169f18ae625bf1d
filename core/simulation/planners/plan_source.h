// What the planning stack drives with at each step (ref/gameformer_planner_loop.md §1 steps 1 and 3):
// the observation and the network's outputs on it, a batch of one — the ego plan (1, 80, 3) in the
// ego frame of now and the decoded levels, the last of which holds the neighbours' predicted futures.
// The network is one source (network_plan_source.h); the expert's logged future is another
// (core/simulation/expert_plan_source.h), so the stack can be checked without a trained network.
#pragma once

#include "core/data/scene.h"
#include "core/model/uniplanner_model.h"
#include "core/simulation/scenario/simulation_log.h"

namespace up::sim {

struct SourcePlan {
  Scene scene;                  // the observation the plan was made on
  model::ModelOutputs outputs;  // plan (1, 80, 3); levels (1, N, M, 80, 4), (1, N, M), ego row first
};

class PlanSource {
 public:
  virtual ~PlanSource() = default;
  virtual void initialize(const Scenario& scenario) = 0;
  virtual SourcePlan plan(const PlannerInput& input) = 0;
};

}  // namespace up::sim
