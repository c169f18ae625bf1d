#include "core/simulation/planning_stack/plan_refinement.h"

#include "core/simulation/planning_stack/path_projection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace up::sim {

namespace {

constexpr std::string_view kWhere = "plan refinement";

[[noreturn]] void reject(std::string_view field, const std::string& what) {
  throw std::invalid_argument(std::string(kWhere) + ": " + std::string(field) + ": " + what);
}

void require_finite(const Tensor& tensor, std::string_view field) {
  for (int64_t i = 0; i < tensor.numel(); ++i)
    if (!std::isfinite(tensor[i])) reject(field, "non-finite value at flat index " + std::to_string(i));
}

void require_shape(const Tensor& tensor, const Shape& shape, std::string_view field) {
  check_shape(tensor, shape, kWhere, field);
  require_finite(tensor, field);
}

void require_finite_path(const ReferencePath& path) {
  for (int i = 0; i < kPathSamples; ++i)
    for (int c = 0; c < path.samples.cols(); ++c)
      if (!std::isfinite(path.samples(i, c)))
        reject("reference path", "non-finite value at row " + std::to_string(i) + ", column " + std::to_string(c));
}

// The current frame (row 20) of the scene's ego and neighbour pasts.
constexpr int kCurrentFrame = kScenePastFrames - 1;

// Step 7: (1, 80, 3) the path rows clip(floor(10·S_k), 0, 1199), columns x, y, θ.
Tensor poses_on_path(const ReferencePath& path, const StepVector& arc_lengths) {
  Tensor plan({1, kStackSteps, 3});
  for (int k = 0; k < kStackSteps; ++k) {
    const double scaled = std::floor(arc_lengths(k) * (1.0 / kPathSpacing));  // GF: s * 10
    const int index = static_cast<int>(std::clamp(scaled, 0.0, static_cast<double>(kPathSamples - 1)));
    for (int c = 0; c < 3; ++c) plan[k * 3 + c] = path.samples(index, c);
  }
  return plan;
}

}  // namespace

NetworkPlanOnPath snap_plan_to_path(const ReferencePath& path, const Tensor& plan) {
  require_shape(plan, {1, kStackSteps, 3}, "outputs.plan");
  NetworkPlanOnPath on_path;
  const PathProjector projector(path);
  double previous = 0.0;
  for (int k = 0; k < kStackSteps; ++k) {
    const int index = projector.nearest_sample(plan[k * 3], plan[k * 3 + 1]);
    on_path.indices[static_cast<size_t>(k)] = index;
    on_path.arc_lengths(k) = kPathSpacing * index;
    on_path.speeds(k) = (on_path.arc_lengths(k) - previous) / kStackDt;
    previous = on_path.arc_lengths(k);
  }
  return on_path;
}

std::vector<NeighborForecast> select_neighbor_forecasts(const model::DecodedLevel& level,
                                                        const Tensor& neighbor_agents_past) {
  const Tensor& trajectory = level.trajectory;
  if (trajectory.rank() != 5)
    reject("outputs.levels.back().trajectory",
           "expected shape (1, N, M, 80, 4), got " + shape_string(trajectory.shape()));
  const int64_t agents = trajectory.dim(1), modes = trajectory.dim(2);
  require_shape(trajectory, {1, agents, modes, kStackSteps, 4}, "outputs.levels.back().trajectory");
  require_shape(level.score, {1, agents, modes}, "outputs.levels.back().score");
  require_shape(neighbor_agents_past, {kSceneNeighbors, kScenePastFrames, kNeighborFeatures},
                "scene.neighbor_agents_past");
  if (agents < 2 || modes < 1)
    reject("outputs.levels.back()", "no neighbour prediction (" + std::to_string(agents) + " agents, " +
                                        std::to_string(modes) + " modes; the ego is agent 0)");
  const int count = static_cast<int>(std::min<int64_t>(agents - 1, kStackNeighbors));
  std::vector<NeighborForecast> forecasts(static_cast<size_t>(count));
  for (int slot = 0; slot < count; ++slot) {
    const int64_t agent = slot + 1;  // decoded row 0 is the ego
    const float* scores = level.score.data() + agent * modes;
    const int64_t mode = std::max_element(scores, scores + modes) - scores;  // first maximum
    const float* means = trajectory.data() + (agent * modes + mode) * kStackSteps * 4;
    NeighborForecast& forecast = forecasts[static_cast<size_t>(slot)];
    for (int t = 0; t < kStackSteps; ++t) {
      forecast.positions(t, 0) = means[t * 4];
      forecast.positions(t, 1) = means[t * 4 + 1];
    }
    const float* current = neighbor_agents_past.data() + (slot * kScenePastFrames + kCurrentFrame) * kNeighborFeatures;
    forecast.current_x = current[neighbor_col::kX];
    forecast.length = current[neighbor_col::kLength];
    forecast.width = current[neighbor_col::kWidth];
  }
  return forecasts;
}

PlanRefinement refine_plan(const ReferencePath& path, const model::ModelOutputs& outputs, const Scene& scene,
                           const GaussNewtonSettings& settings) {
  require_finite_path(path);
  if (outputs.levels.empty()) reject("outputs.levels", "no decoded level");
  require_shape(scene.ego_agent_past, {kScenePastFrames, kEgoPastFeatures}, "scene.ego_agent_past");

  PlanRefinement refined;
  refined.network = snap_plan_to_path(path, outputs.plan);
  const std::vector<NeighborForecast> neighbors =
      select_neighbor_forecasts(outputs.levels.back(), scene.neighbor_agents_past);
  refined.occupancy = refinement_occupancy(occupancy_grid(path, neighbors), refined.network.arc_lengths);

  SpeedRefinementProblem problem;
  const float* ego = scene.ego_agent_past.data() + kCurrentFrame * kEgoPastFeatures;
  problem.speed0 = ego[ego_col::kVx];
  problem.accel0 = ego[ego_col::kAx];
  problem.network_arc_lengths = refined.network.arc_lengths;  // ≥ 0 already (indices ≥ 0)
  for (int k = 0; k < kStackSteps; ++k)                       // floor(10·s_net_k) is idx_k exactly
    problem.target_speeds(k) =
        path.samples(refined.network.indices[static_cast<size_t>(k)], static_cast<int>(PathColumn::kSpeedLimit));
  problem.occupancy = refined.occupancy;
  refined.speeds = refine_speeds(problem, refined.network.speeds, settings);

  refined.plan = poses_on_path(path, refined.speeds.arc_lengths);
  return refined;
}

}  // namespace up::sim
