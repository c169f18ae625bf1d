#include "core/simulation/planners/learned_planner.h"

#include "core/model/gftm_history.h"

#include <cmath>
#include <stdexcept>

namespace up::sim {

LearnedPlanner::LearnedPlanner(LearnedPlannerNetwork network) : network_(network) {
  if (network_.model == nullptr) throw std::invalid_argument("LearnedPlanner: no network");
  if (network_.model->config().use_hftdn && network_.retriever == nullptr)
    throw std::invalid_argument("LearnedPlanner: the network has HFTDN but no dictionary retriever was given");
}

void LearnedPlanner::initialize(const Scenario& scenario) { observations_.emplace(scenario, vehicle_); }

PlannedTrajectory LearnedPlanner::plan(const PlannerInput& input) {
  if (!observations_) throw std::logic_error("LearnedPlanner: plan() before initialize()");
  const Scene scene = observations_->build(input);
  const SceneBatch batch = stack_scenes({&scene, 1});
  const bool hftdn = network_.model->config().use_hftdn;
  if (hftdn)  // retrieval_.futures (1, K, 80, 3)
    network_.retriever->retrieve_into(model::gftm_history_from_ego_past(batch.ego_agent_past), network_.retrieval,
                                      &retrieval_);
  const model::ModelInputs inputs{&batch, hftdn ? &retrieval_.futures : nullptr};
  const model::ModelOutputs outputs =
      network_.model->forward(inputs, model::Mode::kInference, DropoutStep{.training = false}, nullptr);
  return plan_in_world_frame(outputs.plan, input.now().ego.rear_axle);
}

PlannedTrajectory plan_in_world_frame(const Tensor& plan, const Pose& now) {
  const int64_t steps = plan.numel() / 3;
  const double cos_h = std::cos(now.heading), sin_h = std::sin(now.heading);
  PlannedTrajectory trajectory;
  trajectory.interval = 0.1;
  trajectory.poses.reserve(static_cast<size_t>(steps + 1));
  trajectory.poses.push_back(now);
  const float* row = plan.data();
  for (int64_t k = 0; k < steps; ++k, row += 3) {
    const double x = row[0], y = row[1];
    trajectory.poses.push_back({now.x + cos_h * x - sin_h * y, now.y + sin_h * x + cos_h * y,
                                wrap_angle(now.heading + row[2])});
  }
  return trajectory;
}

}  // namespace up::sim
