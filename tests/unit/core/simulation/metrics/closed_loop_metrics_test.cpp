// Each nuPlan closed-loop metric on a hand-built scene with a known answer: a straight two-lane
// world road along +x (lane 0 centred on y = 0, lane 1 on y = 3.5, both 3.5 m wide, limit 15 m/s).
#include "core/geometry/angle.h"
#include "core/simulation/metrics/closed_loop_score.h"
#include "core/simulation/metrics/collision_metrics.h"
#include "core/simulation/metrics/comfort_metric.h"
#include "core/simulation/metrics/map_metrics.h"
#include "core/simulation/metrics/savitzky_golay.h"

#include <gtest/gtest.h>

#include <cmath>

namespace up::sim {
namespace {

const VehicleParameters kVehicle{};

RoadMap two_lane_road() {
  world::RoadMap road;
  for (int i = 0; i < 2; ++i) {
    world::Lane lane;
    lane.id = i;
    lane.roadblock = 0;
    lane.centerline = world::Polyline({{-100.0, 3.5 * i}, {0.0, 3.5 * i}, {300.0, 3.5 * i}});
    lane.speed_limit = 15.0;
    (i == 0 ? lane.left : lane.right) = 1 - i;
    road.lanes.push_back(std::move(lane));
  }
  return RoadMap(std::move(road), 3.5);
}

// The ego centre at (x, y) heading +x with speed v.
EgoState ego_at(double center_x, double y, double v) {
  EgoState e;
  e.rear_axle = rear_axle_pose({center_x, y, 0.0}, kVehicle);
  e.velocity = v;
  return e;
}

ObservedAgent car(int id, double center_x, double y, double v) {
  return {id, AgentType::kVehicle, {{center_x, y, 0.0}, 4.5, 2.0}, {v, 0.0}};
}

// One-frame log.
SimulationLog single_frame(const EgoState& ego, std::vector<ObservedAgent> agents) {
  SimulationLog log;
  log.frames.push_back({ego, std::move(agents), {}});
  return log;
}

// A run at constant speed v along lane 0 with per-frame acceleration a (integrated), `frames` long.
SimulationLog straight_run(int frames, double v0, double accel, double dt = 0.1) {
  SimulationLog log;
  double x = 0.0, v = v0;
  for (int k = 0; k < frames; ++k) {
    EgoState e = ego_at(x, 0.0, v);
    e.acceleration = accel;
    log.frames.push_back({e, {}, {}});
    x += dt * v;
    v += dt * accel;
  }
  return log;
}

const RoadMap kRoad = two_lane_road();

TEST(AtFaultCollisions, EgoRunningIntoAStoppedCarIsAtFault) {
  // Ego front bumper at x = 2.588; stopped car's rear at 2.588 - 0.5.
  const SimulationLog log = single_frame(ego_at(0.0, 0.0, 5.0), {car(7, 2.588 + 2.25 - 0.5, 0.0, 0.0)});
  const auto collisions = find_collisions(log, kRoad, kVehicle);
  ASSERT_EQ(collisions.size(), 1u);
  EXPECT_EQ(collisions[0].type, CollisionType::kStoppedTrack);
  EXPECT_TRUE(collisions[0].at_fault);
  EXPECT_EQ(at_fault_collision_score(collisions), 0.0);
}

TEST(AtFaultCollisions, EgoRunningIntoASlowerLeadIsActiveFrontAndAtFault) {
  const SimulationLog log = single_frame(ego_at(0.0, 0.0, 8.0), {car(7, 2.588 + 2.25 - 0.5, 0.0, 3.0)});
  const auto collisions = find_collisions(log, kRoad, kVehicle);
  ASSERT_EQ(collisions.size(), 1u);
  EXPECT_EQ(collisions[0].type, CollisionType::kActiveFront);
  EXPECT_TRUE(collisions[0].at_fault);
  EXPECT_EQ(at_fault_collision_score(collisions), 0.0);
}

TEST(AtFaultCollisions, BeingRearEndedIsNotAtFault) {
  // A faster car behind touches the ego's rear bumper (at x = -2.588).
  const SimulationLog log = single_frame(ego_at(0.0, 0.0, 5.0), {car(3, -2.588 - 2.25 + 0.5, 0.0, 9.0)});
  const auto collisions = find_collisions(log, kRoad, kVehicle);
  ASSERT_EQ(collisions.size(), 1u);
  EXPECT_EQ(collisions[0].type, CollisionType::kActiveRear);
  EXPECT_FALSE(collisions[0].at_fault);
  EXPECT_EQ(at_fault_collision_score(collisions), 1.0);
  // Hit from behind while stopped: stopped_ego, not at fault either.
  const auto stopped = find_collisions(single_frame(ego_at(0.0, 0.0, 0.0), {car(3, -4.3, 0.0, 9.0)}), kRoad, kVehicle);
  ASSERT_EQ(stopped.size(), 1u);
  EXPECT_EQ(stopped[0].type, CollisionType::kStoppedEgo);
  EXPECT_FALSE(stopped[0].at_fault);
}

TEST(AtFaultCollisions, LateralContactIsAtFaultOnlyWhileStraddlingLanes) {
  // A car alongside in lane 1 touching the ego's left side; ego centred in lane 0: not at fault.
  const ObservedAgent side = car(5, 0.0, 0.5 * kVehicle.width + 1.0 - 0.1, 5.0);
  auto in_lane = find_collisions(single_frame(ego_at(0.0, 0.0, 5.0), {side}), kRoad, kVehicle);
  ASSERT_EQ(in_lane.size(), 1u);
  EXPECT_EQ(in_lane[0].type, CollisionType::kActiveLateral);
  EXPECT_FALSE(in_lane[0].at_fault);
  // The ego straddling the lane line (centre y = 1.75) with the car in lane 1: at fault.
  auto straddling =
      find_collisions(single_frame(ego_at(0.0, 1.75, 5.0), {car(5, 0.0, 3.5 + 0.3, 5.0)}), kRoad, kVehicle);
  ASSERT_EQ(straddling.size(), 1u);
  EXPECT_EQ(straddling[0].type, CollisionType::kActiveLateral);
  EXPECT_TRUE(straddling[0].at_fault);
}

TEST(AtFaultCollisions, ObjectsCountHalfAndEachTrackOnce) {
  ObservedAgent cone{9, AgentType::kStaticObject, {{2.588 + 0.2, 0.0, 0.0}, 0.5, 0.5}, {0.0, 0.0}};
  SimulationLog log = single_frame(ego_at(0.0, 0.0, 5.0), {cone});
  log.frames.push_back(log.frames.front());  // still touching next frame: same collision
  const auto collisions = find_collisions(log, kRoad, kVehicle);
  ASSERT_EQ(collisions.size(), 1u);
  EXPECT_DOUBLE_EQ(at_fault_collision_score(collisions), 0.5);
}

TEST(DrivableArea, CornerFourTenthsOffFailsTwoTenthsPasses) {
  // Lane 0's right edge is y = -1.75; the ego's right corners sit at centre_y - 1.1485.
  const double half_width = 0.5 * kVehicle.width;
  const auto violation_at = [&](double off) {
    return max_drivable_area_violation(single_frame(ego_at(10.0, -1.75 - off + half_width, 5.0), {}), kRoad, kVehicle);
  };
  EXPECT_NEAR(violation_at(0.4), 0.4, 1e-9);
  EXPECT_EQ(drivable_area_score(violation_at(0.4)), 0.0);
  EXPECT_NEAR(violation_at(0.2), 0.2, 1e-9);
  EXPECT_EQ(drivable_area_score(violation_at(0.2)), 1.0);
}

TEST(TimeToCollision, JustUnderAndJustOverTheBound) {
  // Ego at 10 m/s towards a stopped car; gap g bumper to bumper closes at 10 m/s.
  const auto ttc_for_gap = [&](double gap) {
    const SimulationLog log = single_frame(ego_at(0.0, 0.0, 10.0), {car(1, 2.588 + gap + 2.25, 0.0, 0.0)});
    const auto ttc = time_to_collision(log, kRoad, kVehicle, find_collisions(log, kRoad, kVehicle));
    return ttc.front();
  };
  EXPECT_NEAR(ttc_for_gap(8.7), 0.9, 1e-9);  // contact within 0.9 s: under 0.95
  EXPECT_EQ(ttc_score({ttc_for_gap(8.7)}), 0.0);
  EXPECT_NEAR(ttc_for_gap(9.7), 1.0, 1e-9);  // first contact at 1.0 s: over 0.95
  EXPECT_EQ(ttc_score({ttc_for_gap(9.7)}), 1.0);
  EXPECT_TRUE(std::isinf(ttc_for_gap(40.0)));  // beyond the 3 s horizon
}

TEST(TimeToCollision, TracksBehindOrBesideAreIgnoredInLane) {
  const SimulationLog log = single_frame(ego_at(0.0, 0.0, 10.0), {car(1, -10.0, 0.0, 20.0), car(2, 5.0, 3.5, 0.0)});
  EXPECT_TRUE(std::isinf(time_to_collision(log, kRoad, kVehicle, {}).front()));
}

TEST(SavitzkyGolay, ExactOnPolynomialsIncludingTheEnds) {
  std::vector<double> signal;
  for (int k = 0; k < 30; ++k) signal.push_back(3.0 + 2.0 * (0.1 * k) - 0.5 * (0.1 * k) * (0.1 * k));
  const auto smooth = savitzky_golay(signal, 8, 2, 0, 0.1);
  const auto slope = savitzky_golay(signal, 15, 2, 1, 0.1);
  const auto curvature = savitzky_golay(signal, 5, 3, 2, 0.1);
  for (int k = 0; k < 30; ++k) {
    EXPECT_NEAR(smooth[static_cast<size_t>(k)], signal[static_cast<size_t>(k)], 1e-9);
    EXPECT_NEAR(slope[static_cast<size_t>(k)], 2.0 - 0.1 * k, 1e-8);
    EXPECT_NEAR(curvature[static_cast<size_t>(k)], -1.0, 1e-6);
  }
}

TEST(Comfort, BrakingHarderThanTheBoundFails) {
  EXPECT_EQ(comfort_score(comfort_signals(straight_run(40, 15.0, -3.0), kVehicle, 0.1)), 1.0);
  EXPECT_EQ(first_comfort_violation(comfort_signals(straight_run(40, 15.0, -4.2), kVehicle, 0.1)),
            "longitudinal_acceleration");
}

TEST(Comfort, YawRateAboveTheBoundFails) {
  const auto turning = [](double yaw_rate) {
    SimulationLog log;
    for (int k = 0; k < 40; ++k) {
      EgoState e;
      e.rear_axle.heading = wrap_angle(yaw_rate * 0.1 * k);
      e.velocity = 1.0;
      e.yaw_rate = yaw_rate;
      log.frames.push_back({e, {}, {}});
    }
    return comfort_signals(log, kVehicle, 0.1);
  };
  EXPECT_EQ(first_comfort_violation(turning(0.9)), "");
  EXPECT_EQ(first_comfort_violation(turning(1.0)), "yaw_rate");
}

Scenario expert_scenario(double expert_speed, int steps) {
  Scenario s;
  s.name = "test";
  s.type = "test";
  s.history_frames = 0;
  s.simulation_steps = steps;
  s.map = two_lane_road();
  s.route_lanes = {0};
  const SimulationLog expert = straight_run(steps + 1, expert_speed, 0.0);
  for (const auto& f : expert.frames) s.expert.push_back(f.ego);
  return s;
}

TEST(Progress, RatioToTheExpertAndTheMakingProgressThreshold) {
  const Scenario scenario = expert_scenario(10.0, 100);  // 10 m/s for 100 steps of 0.1 s: 100 m
  const RouteProgress half = progress_along_route(straight_run(101, 5.0, 0.0), scenario, kVehicle);
  EXPECT_NEAR(half.expert, 100.0, 1e-6);
  EXPECT_NEAR(half.ratio, 0.5, 1e-6);
  EXPECT_EQ(making_progress_score(half), 1.0);
  const RouteProgress slow = progress_along_route(straight_run(101, 1.5, 0.0), scenario, kVehicle);
  EXPECT_NEAR(slow.ratio, 0.15, 1e-6);
  EXPECT_EQ(making_progress_score(slow), 0.0);
  // Below the 2 m floor both are clamped: a stationary expert and ego score 1.
  const Scenario parked = expert_scenario(0.0, 100);
  EXPECT_EQ(progress_along_route(straight_run(101, 0.0, 0.0), parked, kVehicle).ratio, 1.0);
}

TEST(DrivingDirection, ReversingAlongTheLane) {
  // 3 m/s backwards: 3 m in any 1 s window -> 0.5; 7 m/s -> 0; 1 m/s -> 1.
  for (auto [speed, expected] : {std::pair{1.0, 1.0}, {3.0, 0.5}, {7.0, 0.0}}) {
    const double backward = max_backward_progress(straight_run(30, -speed, 0.0), kRoad, kVehicle, 0.1);
    EXPECT_NEAR(backward, speed * 1.0, 1e-6) << speed;
    EXPECT_EQ(driving_direction_score(backward), expected) << speed;
  }
}

TEST(SpeedLimit, OverspeedIntegratedAgainstTheThreshold) {
  EXPECT_EQ(speed_limit_score(straight_run(101, 15.0, 0.0), kRoad, kVehicle, 0.1), 1.0);
  // 1.115 m/s over the 15 m/s limit at every one of 101 frames over a 10 s run.
  const double half = speed_limit_score(straight_run(101, 16.115, 0.0), kRoad, kVehicle, 0.1);
  EXPECT_NEAR(half, 1.0 - 1.115 * 0.1 * 101 / (2.23 * 10.0), 1e-6);
  EXPECT_EQ(speed_limit_score(straight_run(101, 19.0, 0.0), kRoad, kVehicle, 0.1), 0.0);
}

TEST(ClosedLoopScore, MultipliersAndWeights) {
  ScenarioMetrics m;
  EXPECT_DOUBLE_EQ(closed_loop_scenario_score(m), 1.0);
  m.ttc_within_bound = 0.0;
  EXPECT_DOUBLE_EQ(closed_loop_scenario_score(m), 11.0 / 16.0);
  m.comfortable = 0.0;
  m.speed_limit_compliance = 0.5;
  EXPECT_DOUBLE_EQ(closed_loop_scenario_score(m), 7.0 / 16.0);
  m.driving_direction_compliance = 0.5;
  EXPECT_DOUBLE_EQ(closed_loop_scenario_score(m), 3.5 / 16.0);
  m.no_at_fault_collisions = 0.0;
  EXPECT_DOUBLE_EQ(closed_loop_scenario_score(m), 0.0);
}

TEST(ClosedLoopScore, AggregateIsTheMeanPerTypeAndOverall) {
  std::vector<ScenarioMetrics> all(3);
  all[0].type = "a";
  all[0].score = 1.0;
  all[1].type = "a";
  all[1].score = 0.5;
  all[2].type = "b";
  all[2].score = 0.0;
  all[2].error = "planner failed";
  const ScoreTable t = aggregate_scores(all);
  EXPECT_DOUBLE_EQ(t.type_score.at("a"), 0.75);
  EXPECT_DOUBLE_EQ(t.type_score.at("b"), 0.0);
  EXPECT_DOUBLE_EQ(t.overall, 0.5);
  EXPECT_EQ(t.failed, 1);
}

}  // namespace
}  // namespace up::sim
