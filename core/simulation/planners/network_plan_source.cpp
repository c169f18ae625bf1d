#include "core/simulation/planners/network_plan_source.h"

#include "core/model/gftm_history.h"

#include <stdexcept>

namespace up::sim {

NetworkPlanSource::NetworkPlanSource(LearnedPlannerNetwork network) : network_(network) {
  if (network_.model == nullptr) throw std::invalid_argument("LearnedPlanner: no network");
  if (network_.model->config().use_hftdn && network_.retriever == nullptr)
    throw std::invalid_argument("LearnedPlanner: the network has HFTDN but no dictionary retriever was given");
}

void NetworkPlanSource::initialize(const Scenario& scenario) { observations_.emplace(scenario, vehicle_); }

SourcePlan NetworkPlanSource::plan(const PlannerInput& input) {
  if (!observations_) throw std::logic_error("LearnedPlanner: plan() before initialize()");
  SourcePlan out;
  out.scene = observations_->build(input);
  const SceneBatch batch = stack_scenes({&out.scene, 1});
  const bool hftdn = network_.model->config().use_hftdn;
  if (hftdn)  // retrieval_.futures (1, K, 80, 3)
    network_.retriever->retrieve_into(model::gftm_history_from_ego_past(batch.ego_agent_past), network_.retrieval,
                                      &retrieval_);
  const model::ModelInputs inputs{&batch, hftdn ? &retrieval_.futures : nullptr};
  out.outputs = network_.model->forward(inputs, model::Mode::kInference, DropoutStep{.training = false}, nullptr);
  return out;
}

}  // namespace up::sim
