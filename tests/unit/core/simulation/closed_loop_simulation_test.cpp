// The closed-loop simulator end to end: controller, IDM agents, planners, determinism, and a
// failing planner that costs one scenario and not the run.
#include "core/simulation/agents/idm_agents.h"
#include "core/simulation/agents/kinematic_bicycle.h"
#include "core/simulation/planners/planner_observation.h"
#include "core/simulation/scenario/scenario_catalog.h"
#include "core/simulation/simulator.h"
#include "phases/closed_loop_evaluation.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace up::sim {
namespace {

const VehicleParameters kVehicle{};

TEST(KinematicBicycle, StraightLineAndSteadyTurn) {
  EgoState s;
  s.velocity = 10.0;
  for (int k = 0; k < 10; ++k) s = propagate_bicycle(s, {}, 0.1, kVehicle);
  EXPECT_NEAR(s.rear_axle.x, 10.0, 1e-9);
  EXPECT_NEAR(s.rear_axle.y, 0.0, 1e-12);
  // Held steering angle delta: yaw rate v tan(delta) / L.
  EgoState turn;
  turn.velocity = 5.0;
  turn.steering_angle = 0.1;
  const EgoState next = propagate_bicycle(turn, {}, 0.1, kVehicle);
  EXPECT_NEAR(next.rear_axle.heading, 0.1 * 5.0 * std::tan(0.1) / kVehicle.wheel_base, 1e-12);
  // Acceleration lag: a' = dt / (dt + 0.2) * a_cmd from rest.
  EXPECT_NEAR(propagate_bicycle(EgoState{}, {3.0, 0.0}, 0.1, kVehicle).acceleration, 1.0, 1e-12);
}

TEST(LqrTracker, FollowsAStraightPlanAtItsSpeedAndConvergesLaterally) {
  // Plan: y = 0 at 8 m/s; the ego starts 0.5 m to the left at 6 m/s.
  PlannedTrajectory plan;
  EgoState ego;
  ego.rear_axle = {0.0, 0.5, 0.0};
  ego.velocity = 6.0;
  for (int step = 0; step < 80; ++step) {
    plan.poses.clear();
    for (int k = 0; k <= 80; ++k) plan.poses.push_back({ego.rear_axle.x + 8.0 * 0.1 * k, 0.0, 0.0});
    plan.poses.front().x = ego.rear_axle.x;
    ego = propagate_bicycle(ego, lqr_track(ego, plan, kVehicle), 0.1, kVehicle);
  }
  EXPECT_NEAR(ego.velocity, 8.0, 0.1);
  EXPECT_NEAR(ego.rear_axle.y, 0.0, 0.05);
  EXPECT_NEAR(ego.rear_axle.heading, 0.0, 0.01);
}

TEST(FittedProfiles, RecoverConstantSpeedAndCurvature) {
  // A circle of radius 20 m at 5 m/s: kappa = 0.05.
  std::vector<Pose> poses;
  for (int k = 0; k <= 20; ++k) {
    const double theta = 5.0 * 0.1 * k / 20.0;
    poses.push_back({20.0 * std::sin(theta), 20.0 * (1.0 - std::cos(theta)), theta});
  }
  const FittedProfiles p = fit_velocity_and_curvature(poses, 0.1, 1e-4, 1e-2);
  for (size_t k = 0; k < p.velocity.size(); ++k) {
    EXPECT_NEAR(p.velocity[k], 5.0, 0.01);
    EXPECT_NEAR(p.curvature[k], 0.05, 1e-3);
  }
}

// A log on a straight two-lane world road along +x (lane 0 centred on y = -1.75, lane 1 on
// y = -5.25, limit 13.4 m/s) in which agent 1 drives east at 8 m/s in lane 0 with nothing ahead,
// while the logged ego sits parked in lane 1 beside it. Under reactive agents the simulated ego is
// put into the agent's lane instead: only IDM can make the agent respond to it.
Scenario free_road_scenario() {
  world::RoadMap road;
  for (int i = 0; i < 2; ++i) {
    world::Lane lane;
    lane.id = i;
    lane.centerline = world::Polyline({{-400.0, -1.75 - 3.5 * i}, {400.0, -1.75 - 3.5 * i}});
    lane.speed_limit = 13.4;
    (i == 0 ? lane.right : lane.left) = 1 - i;
    road.lanes.push_back(std::move(lane));
  }
  Scenario scenario;
  scenario.name = "free_road";
  scenario.type = "test";
  scenario.map = RoadMap(std::move(road), 3.5);
  scenario.route_lanes = {0};
  const int frames = scenario.end_frame() + 81;
  EgoState parked;
  parked.rear_axle = rear_axle_pose({-186.0, -5.25, 0.0}, kVehicle);
  scenario.expert.assign(static_cast<size_t>(frames), parked);
  AgentTrack agent{1, AgentType::kVehicle, {}, {0}};
  for (int f = 0; f < frames; ++f)
    agent.states.push_back({{{-216.0 + 8.0 * scenario.dt * f, -1.75, 0.0}, 4.8, 2.0}, {8.0, 0.0}, true});
  scenario.agents.push_back(std::move(agent));
  validate_scenario(scenario);
  return scenario;
}

// Runs the reactive agents against an ego in the inner lane whose centre starts at x0 and moves
// at `speed`; returns the agent's final box and speed and the final bumper gap.
struct FollowResult {
  double gap = 0.0, agent_speed = 0.0, logged_final_speed = 0.0;
};
FollowResult follow_ego(double x0, double speed) {
  const Scenario scenario = free_road_scenario();
  const auto ego_at = [&](int step) {
    EgoState e;
    e.rear_axle = rear_axle_pose({x0 + speed * 0.1 * step, -1.75, 0.0}, kVehicle);
    e.velocity = speed;
    return e;
  };
  IdmAgents agents(scenario, ego_at(0));
  for (int step = 0; step < scenario.simulation_steps; ++step)
    agents.step(ego_at(step), kVehicle, scenario.start_frame() + step + 1);
  FollowResult r;
  for (const ObservedAgent& a : agents.observe()) {
    if (a.id != 1) continue;
    r.agent_speed = a.speed();
    r.gap = (x0 + speed * 0.1 * scenario.simulation_steps - 0.5 * kVehicle.length()) -
            (a.box.center.x + 0.5 * a.box.length);
  }
  r.logged_final_speed = norm(scenario.agents[0].states[static_cast<size_t>(scenario.end_frame())].velocity);
  return r;
}

TEST(IdmAgents, StopBehindAStoppedEgoAtTheMinimumGap) {
  const FollowResult r = follow_ego(-150.0, 0.0);  // the agent starts 62 m behind
  EXPECT_NEAR(r.logged_final_speed, 8.0, 0.1);     // in the log it never had to stop
  EXPECT_LT(r.agent_speed, 0.05);
  EXPECT_GT(r.gap, 0.9);  // s0 = 1 m: stops short of the ego
  EXPECT_LT(r.gap, 2.0);
}

TEST(IdmAgents, KeepTheIdmGapBehindASlowerEgo) {
  // Steady state of IDM behind a 5 m/s lead: gap = (s0 + v T) / sqrt(1 - (v / v0)^4) with v0 = 13.4.
  const FollowResult r = follow_ego(-170.0, 5.0);
  const double expected = (1.0 + 5.0 * 1.5) / std::sqrt(1.0 - std::pow(5.0 / 13.4, 4));
  EXPECT_NEAR(r.agent_speed, 5.0, 0.1);
  EXPECT_NEAR(r.gap, expected, 0.5);
}

TEST(ClosedLoop, LogReplayScoresCloseToOneHundredNonReactive) {
  const phases::SplitOptions split{"synth-random", 1, 1, 11, {}, {}};
  const dist::Communicator comm(dist::Communicator::Mode::kSingleProcess);
  const auto result = phases::run_closed_loop(
      phases::build_split(split, comm), [] { return make_rule_based_planner("log_replay"); }, {}, comm);
  const ScoreTable table = aggregate_scores(result.metrics);
  EXPECT_EQ(table.failed, 0);
  EXPECT_GT(table.overall, 0.85) << "log replay should be near 100 non-reactive";
  for (const ScenarioMetrics& m : result.metrics) EXPECT_EQ(m.no_at_fault_collisions, 1.0) << m.scenario;
}

TEST(ClosedLoop, SameSeedSameScores) {
  const Scenario a = make_scenario("near_multiple_vehicles", 42), b = make_scenario("near_multiple_vehicles", 42);
  SimulationConfig reactive;
  reactive.agents = AgentMode::kReactive;
  auto planner = make_rule_based_planner("pdm_closed");
  const ScenarioMetrics first = evaluate_closed_loop(simulate_scenario(a, *planner, reactive), a, kVehicle);
  const ScenarioMetrics second = evaluate_closed_loop(simulate_scenario(b, *planner, reactive), b, kVehicle);
  EXPECT_EQ(first.score, second.score);
  EXPECT_EQ(first.progress_along_route, second.progress_along_route);
  EXPECT_NE(make_scenario("near_multiple_vehicles", 43).expert[100].rear_axle.x, a.expert[100].rear_axle.x);
}

// A planner that goes wrong at a chosen step.
class BrokenPlanner final : public Planner {
 public:
  enum class Fault { kNan, kTooShort };
  explicit BrokenPlanner(Fault fault) : fault_(fault) {}
  std::string name() const override { return "broken"; }
  void initialize(const Scenario&) override {}
  PlannedTrajectory plan(const PlannerInput& input) override {
    PlannedTrajectory plan;
    const Pose now = input.now().ego.rear_axle;
    const int poses = fault_ == Fault::kTooShort ? 30 : 81;
    for (int k = 0; k < poses; ++k) plan.poses.push_back({now.x + k, now.y, now.heading});
    if (fault_ == Fault::kNan && input.frame >= input.scenario.start_frame() + 5)
      plan.poses[40].y = std::numeric_limits<double>::quiet_NaN();
    return plan;
  }

 private:
  Fault fault_;
};

TEST(ClosedLoop, ABrokenPlannerFailsItsScenarioWithAClearErrorAndTheRunGoesOn) {
  const Scenario scenario = make_scenario("stopping_with_lead", 3);
  BrokenPlanner nan(BrokenPlanner::Fault::kNan);
  try {
    simulate_scenario(scenario, nan, {});
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(scenario.name), std::string::npos) << message;
    EXPECT_NE(message.find("step 5"), std::string::npos) << message;
    EXPECT_NE(message.find("pose 40 is not finite"), std::string::npos) << message;
  }
  const std::vector<phases::ScenarioSpec> split{{"stopping_with_lead", 3}, {"following_lane_with_lead", 4}};
  const dist::Communicator comm(dist::Communicator::Mode::kSingleProcess);
  const auto result = phases::run_closed_loop(
      split, [] { return std::make_unique<BrokenPlanner>(BrokenPlanner::Fault::kTooShort); }, {}, comm);
  ASSERT_EQ(result.metrics.size(), 2u);
  for (const ScenarioMetrics& m : result.metrics) {
    EXPECT_EQ(m.score, 0.0);
    EXPECT_NE(m.error.find("30 poses cover 2.9"), std::string::npos) << m.error;
  }
  EXPECT_EQ(aggregate_scores(result.metrics).failed, 2);
}

TEST(Observation, TheFeatureBuilderSeesTheLeadAheadAndTheRoute) {
  const Scenario scenario = make_scenario("following_lane_with_lead", 5);
  std::vector<SimulationFrame> history;
  for (int f = 0; f <= scenario.start_frame(); ++f) history.push_back(logged_frame(scenario, f));
  ObservationBuilder builder(scenario);
  const Scene scene = builder.build(PlannerInput{scenario, scenario.start_frame(), history});
  validate_scene(scene, "observation");
  // Ego at the origin at t0, moving forward.
  EXPECT_NEAR(scene.ego_agent_past.at({20, 0}), 0.0, 1e-4);
  EXPECT_NEAR(scene.ego_agent_past.at({20, 1}), 0.0, 1e-4);
  EXPECT_GT(scene.ego_agent_past.at({20, 3}), 5.0);
  EXPECT_LT(scene.ego_agent_past.at({0, 0}), -5.0);  // 2 s ago it was behind
  // Neighbour 0 is the agent closest to the ego's rear axle, where the log has it, in the ego frame.
  const Pose ego = scenario.expert[static_cast<size_t>(scenario.start_frame())].rear_axle;
  const AgentState* closest = nullptr;
  bool closest_is_vehicle = false;
  for (const AgentTrack& a : scenario.agents) {
    const AgentState& s = a.states[static_cast<size_t>(scenario.start_frame())];
    if (s.present && (closest == nullptr || norm(s.box.center.position() - ego.position()) <
                                                norm(closest->box.center.position() - ego.position()))) {
      closest = &s;
      closest_is_vehicle = a.type == AgentType::kVehicle || a.type == AgentType::kStaticObject;
    }
  }
  ASSERT_NE(closest, nullptr);
  const Vec2 d = closest->box.center.position() - ego.position();
  const double c = std::cos(ego.heading), sn = std::sin(ego.heading);
  EXPECT_NEAR(scene.neighbor_agents_past.at({0, 20, 0}), c * d.x + sn * d.y, 1e-3);
  EXPECT_NEAR(scene.neighbor_agents_past.at({0, 20, 1}), -sn * d.x + c * d.y, 1e-3);
  EXPECT_EQ(scene.neighbor_agents_past.at({0, 20, 8}), closest_is_vehicle ? 1.0f : 0.0f);  // is_vehicle
  // The scenario's lead is among the neighbours: a vehicle ahead in the ego's lane within 40 m.
  bool lead_seen = false;
  for (int64_t n = 0; n < kSceneNeighbors; ++n) {
    const float x = scene.neighbor_agents_past.at({n, 20, 0}), y = scene.neighbor_agents_past.at({n, 20, 1});
    lead_seen = lead_seen ||
                (scene.neighbor_agents_past.at({n, 20, 8}) == 1.0f && x > 0.0f && x < 45.0f && std::abs(y) < 1.75f);
  }
  EXPECT_TRUE(lead_seen);
  // Lanes and route lanes are filled; the future is zero in closed loop.
  EXPECT_NE(scene.lanes.at({0, 0, 0}), 0.0f);
  EXPECT_NE(scene.route_lanes.at({0, 0, 0}), 0.0f);
  EXPECT_EQ(scene.ego_agent_future.at({79, 0}), 0.0f);
}

}  // namespace
}  // namespace up::sim

namespace up::phases {
namespace {

TEST(HardSplitCache, TheChosenScenariosAreWrittenOnceAndReadBackAndABadFileIsAClearError) {
  SplitOptions options{"synth-hard", 1, 1, 2026, {"stopping_with_lead"}, ""};
  options.cache_dir =
      (std::filesystem::temp_directory_path() / ("hard_split_cache_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(options.cache_dir);
  const dist::Communicator comm(dist::Communicator::Mode::kSingleProcess);
  const std::vector<ScenarioSpec> chosen = build_split(options, comm);
  ASSERT_EQ(chosen.size(), 1u);
  ASSERT_TRUE(std::filesystem::exists(hard_split_file(options)));
  const std::vector<ScenarioSpec> again = build_split(options, comm);  // read, not simulated
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].type, chosen[0].type);
  EXPECT_EQ(again[0].seed, chosen[0].seed);
  std::ofstream(hard_split_file(options)) << "stopping_with_lead twelve\n";
  try {
    build_split(options, comm);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(hard_split_file(options) + ": line 1 is not 'type seed'"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(options.cache_dir);
}

}  // namespace
}  // namespace up::phases
