// Steps 4-7 end to end (plan_refinement.h) on a straight path along x (sample i at x = 0.1·i m):
// the snap of the network plan, the neighbour selection from the last decoded level (best mode,
// agent row n = scene slot n − 1), the poses read back from the path, and bad input.
#include "core/simulation/planning_stack/plan_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace up::sim {
namespace {

constexpr int kX = static_cast<int>(PathColumn::kX);
constexpr int kAgents = 1 + kStackNeighbors, kModes = 6;

std::unique_ptr<ReferencePath> straight_path(float speed_limit) {
  auto path = std::make_unique<ReferencePath>();
  path->samples.setZero();
  for (int i = 0; i < kPathSamples; ++i) {
    path->samples(i, kX) = 0.1f * static_cast<float>(i);
    path->samples(i, static_cast<int>(PathColumn::kSpeedLimit)) = speed_limit;
  }
  return path;
}

// The network's outputs on a batch of one: the ego plan at `speed` along x, every neighbour mode
// far off the path (y = 50) with score 0.
model::ModelOutputs network_outputs(double speed) {
  model::ModelOutputs outputs;
  outputs.plan = Tensor({1, kStackSteps, 3});
  for (int k = 0; k < kStackSteps; ++k) outputs.plan[k * 3] = static_cast<float>(speed * kStackDt * (k + 1));
  model::DecodedLevel level;
  level.trajectory = Tensor({1, kAgents, kModes, kStackSteps, 4});
  for (int64_t i = 0; i < level.trajectory.numel(); i += 4) level.trajectory[i + 1] = 50.0f;
  level.score = Tensor({1, kAgents, kModes});
  outputs.levels = {model::DecodedLevel{}, level};  // the refinement reads the last level
  return outputs;
}

// Mode `mode` of decoded agent `agent` stands at (x, y) for all 80 steps with score `score`.
void place_mode(model::ModelOutputs& outputs, int agent, int mode, float x, float y, float score) {
  model::DecodedLevel& level = outputs.levels.back();
  for (int t = 0; t < kStackSteps; ++t) {
    float* mean = level.trajectory.data() + ((agent * kModes + mode) * kStackSteps + t) * 4;
    mean[0] = x;
    mean[1] = y;
  }
  level.score[agent * kModes + mode] = score;
}

// The scene: the ego driving at `speed`, every neighbour slot empty.
Scene scene_with(double speed) {
  Scene scene = Scene::zeros();
  scene.ego_agent_past[(kScenePastFrames - 1) * kEgoPastFeatures + ego_col::kVx] = static_cast<float>(speed);
  return scene;
}

// Neighbour slot `slot` present now at x with a length × width box.
void place_neighbor(Scene& scene, int slot, float x, float length, float width) {
  float* current =
      scene.neighbor_agents_past.data() + (slot * kScenePastFrames + kScenePastFrames - 1) * kNeighborFeatures;
  current[neighbor_col::kX] = x;
  current[neighbor_col::kLength] = length;
  current[neighbor_col::kWidth] = width;
}

TEST(PlanRefinement, SnapsThePlanToItsNearestSamples) {
  const auto path = straight_path(10.0f);
  Tensor plan({1, kStackSteps, 3});
  for (int k = 0; k < kStackSteps; ++k) {
    plan[k * 3] = 0.52f + 0.3f * k;  // 0.52, 0.82, ...
    plan[k * 3 + 1] = 0.7f;          // off the path: only the along-path sample counts
  }
  plan[2 * 3] = 0.1f;  // the third point snaps back behind the second: a negative ds_init
  const NetworkPlanOnPath on = snap_plan_to_path(*path, plan);
  EXPECT_EQ(on.indices[0], 5);
  EXPECT_EQ(on.indices[1], 8);
  EXPECT_EQ(on.indices[2], 1);
  EXPECT_DOUBLE_EQ(on.arc_lengths(1), 0.1 * 8);
  EXPECT_NEAR(on.speeds(0), 5.0, 1e-12);  // (0.5 − 0) / 0.1
  EXPECT_NEAR(on.speeds(1), 3.0, 1e-12);
  EXPECT_NEAR(on.speeds(2), -7.0, 1e-12);
}

TEST(PlanRefinement, SelectsTheBestModeOfEachNeighbourFromItsOwnSlot) {
  model::ModelOutputs outputs = network_outputs(10.0);
  place_mode(outputs, 0, 2, 1.0f, 0.0f, 9.0f);  // the ego row: never a neighbour
  place_mode(outputs, 3, 1, 30.0f, 0.0f, 0.4f);
  place_mode(outputs, 3, 4, 60.0f, 1.0f, 0.9f);  // agent 3's best mode
  place_mode(outputs, 3, 5, 70.0f, 1.0f, 0.9f);  // a tie: the first maximum wins
  Scene scene = scene_with(10.0);
  place_neighbor(scene, 2, 55.0f, 4.5f, 1.9f);  // agent 3 is scene slot 2
  const std::vector<NeighborForecast> forecasts =
      select_neighbor_forecasts(outputs.levels.back(), scene.neighbor_agents_past);
  ASSERT_EQ(forecasts.size(), static_cast<size_t>(kStackNeighbors));
  EXPECT_EQ(forecasts[2].positions(0, 0), 60.0);
  EXPECT_EQ(forecasts[2].positions(79, 1), 1.0);
  EXPECT_EQ(forecasts[2].current_x, 55.0);
  EXPECT_FLOAT_EQ(forecasts[2].length, 4.5f);
  EXPECT_FLOAT_EQ(forecasts[2].width, 1.9f);
  EXPECT_EQ(forecasts[0].current_x, 0.0);         // slot 0 is empty
  EXPECT_EQ(forecasts[0].positions(0, 1), 50.0);  // and its (all-zero-score) mode 0 is read
}

TEST(PlanRefinement, FreeRoadKeepsTheNetworksSpeedOnThePath) {
  const auto path = straight_path(10.0f);
  const PlanRefinement refined = refine_plan(*path, network_outputs(10.0), scene_with(10.0));
  ASSERT_EQ(refined.plan.shape(), (Shape{1, kStackSteps, 3}));
  EXPECT_FALSE(refined.speeds.solve_failed);
  EXPECT_EQ(refined.occupancy.sum(), 0.0);
  for (int k = 0; k < kStackSteps; ++k) {
    // Every pose is the path row floor(10·S_k) (y = θ = 0 here).
    const int index = static_cast<int>(std::floor(refined.speeds.arc_lengths(k) * 10.0));
    EXPECT_EQ(refined.plan[k * 3], path->samples(index, kX)) << "step " << k;
    EXPECT_EQ(refined.plan[k * 3 + 1], 0.0f);
    EXPECT_EQ(refined.plan[k * 3 + 2], 0.0f);
    EXPECT_NEAR(refined.speeds.speeds(k), 10.0, 0.5) << "step " << k;
  }
}

TEST(PlanRefinement, APredictedStoppedCarSlowsThePlanButAnEmptySlotDoesNot) {
  const auto path = straight_path(10.0f);
  model::ModelOutputs outputs = network_outputs(10.0);
  place_mode(outputs, 1, 0, 25.0f, 0.0f, 1.0f);  // slot 0: stopped at 25 m, on the path
  place_mode(outputs, 2, 0, 15.0f, 0.0f, 1.0f);  // slot 1: also on the path, but an empty slot
  Scene scene = scene_with(10.0);
  place_neighbor(scene, 0, 25.0f, 4.5f, 2.0f);
  const PlanRefinement refined = refine_plan(*path, outputs, scene);
  // Occupied from 25 − (2.25 + 3) = 19.75 m: cells 19..27, masked to j > s_net(t) = t + 1 m.
  EXPECT_EQ(refined.occupancy(0, 19), 1.0);
  EXPECT_EQ(refined.occupancy(0, 27), 1.0);
  EXPECT_EQ(refined.occupancy(0, 28), 0.0);
  EXPECT_EQ(refined.occupancy(0, 14), 0.0);   // slot 1 would put cells 9..17 here
  EXPECT_EQ(refined.occupancy(25, 19), 0.0);  // the network is at 26 m at 2.6 s
  EXPECT_LT(refined.speeds.arc_lengths(29), refined.network.arc_lengths(29));
}

TEST(PlanRefinement, PosesStallAtThePathEnd) {
  // 20 m/s for 8 s is 160 m: the plan runs off the 120 m path and stays on its last row.
  const auto path = straight_path(15.0f);
  const PlanRefinement refined = refine_plan(*path, network_outputs(20.0), scene_with(20.0));
  EXPECT_EQ(refined.network.indices[kStackSteps - 1], kPathSamples - 1);
  ASSERT_GT(refined.speeds.arc_lengths(kStackSteps - 1), 120.0);
  EXPECT_EQ(refined.plan[(kStackSteps - 1) * 3], path->samples(kPathSamples - 1, kX));
}

// Each bad input throws std::invalid_argument naming its field.
void expect_rejected(const std::function<void()>& call, const std::string& field) {
  try {
    call();
    ADD_FAILURE() << "no error for " << field;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("plan refinement"), std::string::npos) << error.what();
  }
}

TEST(PlanRefinement, BadInputNamesTheField) {
  const auto path = straight_path(10.0f);
  const Scene scene = scene_with(10.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  model::ModelOutputs nan_plan = network_outputs(10.0);
  nan_plan.plan[40 * 3 + 1] = nan;
  expect_rejected([&] { refine_plan(*path, nan_plan, scene); }, "outputs.plan: non-finite value at flat index 121");

  model::ModelOutputs short_plan = network_outputs(10.0);
  short_plan.plan = Tensor({1, 79, 3});
  expect_rejected([&] { refine_plan(*path, short_plan, scene); }, "outputs.plan");

  model::ModelOutputs no_levels = network_outputs(10.0);
  no_levels.levels.clear();
  expect_rejected([&] { refine_plan(*path, no_levels, scene); }, "outputs.levels");

  model::ModelOutputs ego_only = network_outputs(10.0);  // a network that predicts no neighbour
  ego_only.levels.back().trajectory = Tensor({1, 1, kModes, kStackSteps, 4});
  ego_only.levels.back().score = Tensor({1, 1, kModes});
  expect_rejected([&] { refine_plan(*path, ego_only, scene); }, "no neighbour prediction");

  model::ModelOutputs nan_score = network_outputs(10.0);
  nan_score.levels.back().score[7] = nan;
  expect_rejected([&] { refine_plan(*path, nan_score, scene); }, "outputs.levels.back().score");

  Scene nan_scene = scene;
  nan_scene.neighbor_agents_past[3] = nan;
  expect_rejected([&] { refine_plan(*path, network_outputs(10.0), nan_scene); }, "scene.neighbor_agents_past");

  auto nan_path = straight_path(10.0f);
  nan_path->samples(600, static_cast<int>(PathColumn::kSpeedLimit)) = nan;
  expect_rejected([&] { refine_plan(*nan_path, network_outputs(10.0), scene); },
                  "reference path: non-finite value at row 600, column 4");
}

}  // namespace
}  // namespace up::sim
