// The planner with GameFormer-Planner's planning stack (core/simulation/planners/stack_planner.h):
// driven by the expert's own future as its "network" (core/simulation/expert_plan_source.h) it
// scores in closed loop within 3 points of log replay; and every fallback is taken, recorded with
// its step and reason, and drives the raw plan.
#include "core/simulation/planners/stack_planner.h"

#include "core/simulation/expert_plan_source.h"
#include "core/simulation/metrics/closed_loop_score.h"
#include "core/simulation/planners/learned_planner.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/simulation/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

namespace up::sim {
namespace {

// The mean closed-loop score x100 of a planner over one scenario of each type.
double mean_score(Planner& planner, const std::vector<Scenario>& scenarios) {
  double sum = 0.0;
  for (const Scenario& scenario : scenarios) {
    const SimulationLog log = simulate_scenario(scenario, planner, SimulationConfig{});
    const ScenarioMetrics metrics = evaluate_closed_loop(log, scenario, VehicleParameters{});
    EXPECT_TRUE(metrics.error.empty()) << scenario.name << ": " << metrics.error;
    sum += metrics.score;
  }
  return 100.0 * sum / static_cast<double>(scenarios.size());
}

TEST(StackPlanner, TheExpertsFutureThroughTheStackScoresWithin3PointsOfLogReplay) {
  std::vector<Scenario> scenarios;
  for (const std::string& type : scenario_types()) scenarios.push_back(make_scenario(type, 11));
  auto replay = make_rule_based_planner("log_replay");
  const double log_replay = mean_score(*replay, scenarios);
  StackPlanner stacked(std::make_unique<ExpertPlanSource>());
  EXPECT_EQ(stacked.name(), "uniplanner");
  const double with_stack = mean_score(stacked, scenarios);
  std::cout << "mean score x100 over " << scenarios.size() << " scenarios: log replay " << log_replay
            << ", the expert's future through the stack " << with_stack << "\n";
  EXPECT_NEAR(with_stack, log_replay, 3.0);
}

// A source that returns fixed outputs whatever the input: the plan 1 m/s straight ahead, and
// `levels` decoded levels of one mode with no neighbour.
class FixedSource final : public PlanSource {
 public:
  explicit FixedSource(bool with_levels, float plan_value = 0.0f)
      : with_levels_(with_levels), nan_(std::isnan(plan_value)) {}
  void initialize(const Scenario&) override {}
  SourcePlan plan(const PlannerInput&) override {
    SourcePlan out;
    out.scene.ego_agent_past = Tensor({kScenePastFrames, kEgoPastFeatures});
    out.scene.neighbor_agents_past = Tensor({kSceneNeighbors, kScenePastFrames, kNeighborFeatures});
    out.outputs.plan = Tensor({1, kSceneFutureSteps, kPoseFeatures});
    for (int64_t t = 0; t < kSceneFutureSteps; ++t) out.outputs.plan.at({0, t, 0}) = 0.1f * static_cast<float>(t + 1);
    if (nan_) out.outputs.plan.at({0, 5, 1}) = std::numeric_limits<float>::quiet_NaN();
    if (with_levels_) out.outputs.levels.push_back({Tensor({1, 11, 1, kSceneFutureSteps, 4}), Tensor({1, 11, 1})});
    return out;
  }

 private:
  bool with_levels_, nan_;
};

// A straight 300 m lane along +x, the route, and a one-frame history with the ego at `ego`.
struct StraightRoad {
  Scenario scenario;
  std::vector<SimulationFrame> history;
  explicit StraightRoad(Pose ego) {
    world::RoadMap map;
    world::Lane lane;
    std::vector<world::Vec2> points;
    for (int i = 0; i <= 300; ++i) points.emplace_back(-50.0 + i, 0.0);
    lane.centerline = world::Polyline(std::move(points));
    map.lanes.push_back(std::move(lane));
    scenario.name = "straight_road";
    scenario.map = RoadMap(std::move(map), 3.5);
    scenario.route_lanes = {0};
    history.resize(1);
    history[0].ego.rear_axle = ego;
    history[0].ego.velocity = 1.0;
  }
  PlannerInput input(int frame) const { return {scenario, frame, history}; }
};

TEST(StackPlanner, OnTheRouteTheRefinedPlanFollowsThePathAndNothingFallsBack) {
  const StraightRoad road({0.0, 0.0, 0.0});
  StackPlanner planner(std::make_unique<FixedSource>(true));
  planner.initialize(road.scenario);
  const PlannedTrajectory plan = planner.plan(road.input(road.scenario.start_frame()));
  ASSERT_EQ(plan.poses.size(), 81u);
  for (const Pose& p : plan.poses) EXPECT_NEAR(p.y, 0.0, 1e-3);  // on the lane's centre
  EXPECT_EQ(planner.fallbacks().planning_steps, 1);
  EXPECT_TRUE(planner.fallbacks().fallbacks.empty());
}

TEST(StackPlanner, OffTheRouteItDrivesTheRawPlanAndRecordsTheStep) {
  const StraightRoad road({0.0, 10.0, 0.3});  // 8.25 m beyond the lane's edge
  StackPlanner planner(std::make_unique<FixedSource>(true));
  planner.initialize(road.scenario);
  const PlannedTrajectory plan = planner.plan(road.input(road.scenario.start_frame() + 7));
  const Tensor raw_plan = FixedSource(true).plan(road.input(0)).outputs.plan;
  const PlannedTrajectory raw = plan_in_world_frame(raw_plan, {0.0, 10.0, 0.3});
  ASSERT_EQ(plan.poses.size(), raw.poses.size());
  for (size_t k = 0; k < plan.poses.size(); ++k) EXPECT_EQ(plan.poses[k].x, raw.poses[k].x) << k;
  const PlannerFallbacks report = planner.fallbacks();
  EXPECT_EQ(report.planning_steps, 1);
  ASSERT_EQ(report.fallbacks.size(), 1u);
  EXPECT_EQ(report.fallbacks[0].step, 7);
  EXPECT_EQ(report.fallbacks[0].reason, "off_route");
  planner.initialize(road.scenario);  // a new scenario starts a new report
  EXPECT_EQ(planner.fallbacks().planning_steps, 0);
}

TEST(StackPlanner, ARouteThatLeavesTheMapIsAClearErrorAndReportsNoStaleSteps) {
  StraightRoad road({0.0, 0.0, 0.0});
  StackPlanner planner(std::make_unique<FixedSource>(true));
  planner.initialize(road.scenario);
  planner.plan(road.input(road.scenario.start_frame()));
  road.scenario.route_lanes = {0, 7};
  try {
    planner.initialize(road.scenario);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario straight_road: route_lanes: route lane 7 is not on the map"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(planner.fallbacks().planning_steps, 0);
}

TEST(StackPlanner, OutputsWithoutPredictionsFallBack) {
  const StraightRoad road({0.0, 0.0, 0.0});
  StackPlanner planner(std::make_unique<FixedSource>(false));
  planner.initialize(road.scenario);
  planner.plan(road.input(road.scenario.start_frame()));
  ASSERT_EQ(planner.fallbacks().fallbacks.size(), 1u);
  EXPECT_EQ(planner.fallbacks().fallbacks[0].reason, "no_predictions");
}

TEST(StackPlanner, ANonFinitePlanFallsBackAndTheSimulatorNamesTheStep) {
  const StraightRoad road({0.0, 0.0, 0.0});
  StackPlanner planner(std::make_unique<FixedSource>(true, std::numeric_limits<float>::quiet_NaN()));
  planner.initialize(road.scenario);
  const PlannedTrajectory plan = planner.plan(road.input(road.scenario.start_frame()));
  ASSERT_EQ(planner.fallbacks().fallbacks.size(), 1u);
  EXPECT_EQ(planner.fallbacks().fallbacks[0].reason, "network_plan_not_finite");
  EXPECT_TRUE(std::isnan(plan.poses[6].y));  // the raw plan, whose NaN the simulator reports (validate_plan)
  EXPECT_THROW(validate_plan(plan, 8.0), std::invalid_argument);
}

}  // namespace
}  // namespace up::sim
