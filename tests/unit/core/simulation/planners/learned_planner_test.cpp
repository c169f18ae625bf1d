// The learned planner in the closed loop: its plan goes from the ego frame of now to the world
// frame, and a (random-weight, narrow) UniPlanner network drives a scenario to a finite score,
// the same on every run.
#include "core/simulation/planners/learned_planner.h"

#include "core/model/uniplanner_model.h"
#include "core/simulation/metrics/closed_loop_score.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/simulation/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace up::sim {
namespace {

TEST(LearnedPlanner, PlanInWorldFrameRotatesAndTranslatesFromTheEgoFrame) {
  Tensor plan({2, 3});
  const float rows[] = {1.0f, 0.0f, 0.0f, 2.0f, 1.0f, 0.5f};  // ahead; ahead-left, turned 0.5 rad
  std::copy(std::begin(rows), std::end(rows), plan.data());
  const Pose now{10.0, -3.0, std::numbers::pi / 2};  // facing +y
  const PlannedTrajectory world = plan_in_world_frame(plan, now);
  ASSERT_EQ(world.poses.size(), 3u);
  EXPECT_EQ(world.interval, 0.1);
  EXPECT_EQ(world.poses[0].x, now.x);
  EXPECT_NEAR(world.poses[1].x, 10.0, 1e-12);
  EXPECT_NEAR(world.poses[1].y, -2.0, 1e-12);
  EXPECT_NEAR(world.poses[2].x, 9.0, 1e-12);  // left of +y is -x
  EXPECT_NEAR(world.poses[2].y, -1.0, 1e-12);
  EXPECT_NEAR(world.poses[2].heading, std::numbers::pi / 2 + 0.5, 1e-6);
}

model::UniPlannerConfig narrow_network(bool hftdn) {
  model::UniPlannerConfig config = model::paper_config();  // GameFormer's scene sizes
  config.d = 16;
  config.heads = 2;
  config.ffn = 32;
  config.encoder_layers = 1;
  config.decoder_levels = 0;
  config.modes = 2;
  config.candidates = 3;
  config.groups = 1;
  config.use_hftdn = hftdn;
  return config;
}

TEST(LearnedPlanner, DrivesAScenarioToAFiniteScoreTheSameOnEveryRun) {
  model::UniPlannerModel network(narrow_network(false), 5);
  network.set_mode(model::Mode::kInference);
  const Scenario scenario = make_scenario("following_lane_with_lead", 8);
  double scores[2];
  for (double& score : scores) {
    LearnedPlanner planner({&network, nullptr, {}});
    SimulationConfig config;
    config.keep_plans = true;
    const SimulationLog log = simulate_scenario(scenario, planner, config);
    ASSERT_FALSE(log.plans.empty());
    for (const PlannedTrajectory& plan : log.plans) {
      EXPECT_EQ(plan.poses.size(), 81u);
      EXPECT_NO_THROW(validate_plan(plan, 8.0));
    }
    const ScenarioMetrics metrics = evaluate_closed_loop(log, scenario, VehicleParameters{});
    EXPECT_TRUE(metrics.error.empty()) << metrics.error;
    EXPECT_TRUE(std::isfinite(metrics.score));
    score = metrics.score;
  }
  EXPECT_EQ(scores[0], scores[1]);
}

// Why NR-CLS could equal R-CLS: not because the network misses the reactive agents. With IDM agents
// its observation (and so its plan) changes from the first step the agents move differently from
// the log, while a planner that ignores agents (log replay) plans the same in both modes.
TEST(LearnedPlanner, ReactiveAgentsReachItsObservationAndChangeItsPlans) {
  model::UniPlannerModel network(narrow_network(false), 5);
  network.set_mode(model::Mode::kInference);
  const Scenario scenario = make_scenario("near_multiple_vehicles", 4);
  const auto plans = [&](Planner& planner, AgentMode agents) {
    SimulationConfig config;
    config.keep_plans = true;
    config.agents = agents;
    return simulate_scenario(scenario, planner, config).plans;
  };
  LearnedPlanner learned({&network, nullptr, {}});
  const std::vector<PlannedTrajectory> log_agents = plans(learned, AgentMode::kNonReactive);
  const std::vector<PlannedTrajectory> idm_agents = plans(learned, AgentMode::kReactive);
  ASSERT_EQ(log_agents.size(), idm_agents.size());
  EXPECT_EQ(log_agents[0].poses[80].x, idm_agents[0].poses[80].x);  // t0: the same logged history
  double largest = 0.0;
  for (size_t step = 0; step < log_agents.size(); ++step)
    largest = std::max(largest, std::abs(log_agents[step].poses[80].x - idm_agents[step].poses[80].x) +
                                    std::abs(log_agents[step].poses[80].y - idm_agents[step].poses[80].y));
  EXPECT_GT(largest, 1e-3);
  auto replay = make_rule_based_planner("log_replay");
  const std::vector<PlannedTrajectory> a = plans(*replay, AgentMode::kNonReactive),
                                       b = plans(*replay, AgentMode::kReactive);
  for (size_t step = 0; step < a.size(); ++step) EXPECT_EQ(a[step].poses[80].x, b[step].poses[80].x);
}

TEST(LearnedPlanner, RefusesAnHftdnNetworkWithoutARetriever) {
  model::UniPlannerModel network(narrow_network(true), 5);
  try {
    LearnedPlanner planner({&network, nullptr, {}});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no dictionary retriever"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up::sim
