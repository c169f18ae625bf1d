#include "core/simulation/expert_plan_source.h"

#include "core/simulation/simulator.h"

#include <algorithm>
#include <span>
#include <stdexcept>

namespace up::sim {
namespace {

constexpr int kPredictedAgents = 11;  // the ego and the scene's first 10 neighbours, as GameFormer predicts

}  // namespace

void ExpertPlanSource::initialize(const Scenario& scenario) {
  observations_.emplace(scenario);
  log_.clear();
  for (int f = 0; f < scenario.num_frames(); ++f) log_.push_back(logged_frame(scenario, f));
}

SourcePlan ExpertPlanSource::plan(const PlannerInput& input) {
  if (!observations_) throw std::logic_error("ExpertPlanSource: plan() before initialize()");
  const size_t first = static_cast<size_t>(input.frame) + 1;
  const size_t count = std::min<size_t>(kSceneFutureSteps, log_.size() > first ? log_.size() - first : 0);
  SourcePlan out;
  out.scene = observations_->build(input, std::span<const SimulationFrame>(log_.data() + first, count));
  const Tensor& ego = out.scene.ego_agent_future;  // (80, 3)
  out.outputs.plan = ego.reshaped({1, kSceneFutureSteps, kPoseFeatures});
  // (1, 11, 1, 80, 4): the ego's plan, then each neighbour slot's logged future; log σ = 0, one mode.
  model::DecodedLevel level{Tensor({1, kPredictedAgents, 1, kSceneFutureSteps, 4}), Tensor({1, kPredictedAgents, 1})};
  for (int64_t t = 0; t < kSceneFutureSteps; ++t)
    for (int64_t n = 0; n < kPredictedAgents; ++n)
      for (int64_t c = 0; c < 2; ++c)
        level.trajectory.at({0, n, 0, t, c}) =
            n == 0 ? ego.at({t, c}) : out.scene.neighbor_agents_future.at({n - 1, t, c});
  out.outputs.levels.push_back(std::move(level));
  return out;
}

}  // namespace up::sim
