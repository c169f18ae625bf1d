// The route path planner (core/simulation/planning_stack/route_path_planner.h) on hand-built maps
// whose answer is known: a straight road, a left and a right turn at a junction, a lane change an
// obstacle forces, a red light, a route that ends, and each fallback; and its pieces (the lattice's
// target indices and Bézier ends, numpy-style curvature, the natural spline, the square-capped corridor).
#include "core/simulation/planning_stack/route_path_planner.h"

#include "core/simulation/planning_stack/buffered_path.h"
#include "core/simulation/planning_stack/lattice_paths.h"
#include "core/simulation/planning_stack/path_smoothing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace up::sim {
namespace {

constexpr double kLaneWidth = 3.5;
constexpr double kPi = std::numbers::pi;

world::Polyline straight(world::Vec2 from, world::Vec2 to) {
  const int n = static_cast<int>(std::ceil((to - from).norm())) + 1;  // 1 m vertices, as the world's maps
  std::vector<world::Vec2> points;
  for (int i = 0; i < n; ++i) points.push_back(from + (to - from) * (static_cast<double>(i) / (n - 1)));
  return world::Polyline(std::move(points));
}

// A quarter circle from `from` heading `heading`, turning left (+1) or right (-1) with `radius`.
world::Polyline quarter_turn(world::Vec2 from, double heading, double radius, int side) {
  const world::Vec2 left(-std::sin(heading), std::cos(heading));
  const world::Vec2 centre = from + side * radius * left;
  std::vector<world::Vec2> points;
  const int n = static_cast<int>(std::ceil(radius * kPi / 2)) + 1;
  for (int i = 0; i < n; ++i) {
    const double a = heading - side * kPi / 2 + side * (kPi / 2) * i / (n - 1);  // angle of the point about the centre
    points.push_back(centre + radius * world::Vec2(std::cos(a), std::sin(a)));
  }
  return world::Polyline(std::move(points));
}

int add_lane(world::RoadMap& map, world::Polyline line, int roadblock, double limit = 10.0) {
  world::Lane lane;
  lane.id = static_cast<int>(map.lanes.size());
  lane.centerline = std::move(line);
  lane.roadblock = roadblock;
  lane.speed_limit = limit;
  map.lanes.push_back(std::move(lane));
  return map.lanes.back().id;
}

void link(world::RoadMap& map, int from, int to) {
  map.lanes[static_cast<size_t>(from)].successors.push_back(to);
  map.lanes[static_cast<size_t>(to)].predecessors.push_back(from);
}

Scenario scenario_on(world::RoadMap map, std::vector<int> route) {
  Scenario s;
  s.name = "hand_built";
  s.map = RoadMap(std::move(map), kLaneWidth);
  s.route_lanes = std::move(route);
  return s;
}

SimulationFrame frame_at(Pose rear_axle, double speed) {
  SimulationFrame f;
  f.ego.rear_axle = rear_axle;
  f.ego.velocity = speed;
  return f;
}

float at(const ReferencePath& path, int row, PathColumn column) { return path.samples(row, static_cast<int>(column)); }

// The samples' arc length in the ego frame, to check the 0.1 m spacing.
double sample_step(const ReferencePath& path, int row) {
  return std::hypot(at(path, row + 1, PathColumn::kX) - at(path, row, PathColumn::kX),
                    at(path, row + 1, PathColumn::kY) - at(path, row, PathColumn::kY));
}

TEST(RoutePathPlanner, StraightRoadFollowsTheLaneCentreAtTheLanesLimit) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-50, 0}, {100, 0}), 0, 10.0);
  const int b = add_lane(map, straight({100, 0}, {250, 0}), 1, 10.0);
  link(map, a, b);
  const Scenario scenario = scenario_on(std::move(map), {a, b});
  const RoutePathPlanner planner(scenario);
  const RoutePath path = planner.plan(frame_at({0.0, 0.0, 0.0}, 5.0));
  ASSERT_EQ(path.failure, PathFailure::kNone);
  ASSERT_TRUE(path.reference);
  EXPECT_EQ(path.lanes, (std::vector<int>{a, b}));
  EXPECT_EQ(path.smoothed_samples, static_cast<size_t>(kPathSamples));  // 250 m of route: truncated at 120 m
  for (int i = 0; i < kPathSamples; i += 37) {
    EXPECT_NEAR(at(*path.reference, i, PathColumn::kX), 0.1 * i, 2e-3) << i;
    EXPECT_NEAR(at(*path.reference, i, PathColumn::kY), 0.0, 1e-3) << i;
    EXPECT_NEAR(at(*path.reference, i, PathColumn::kHeading), 0.0, 1e-4) << i;
    EXPECT_NEAR(at(*path.reference, i, PathColumn::kCurvature), 0.0, 1e-4) << i;
    EXPECT_EQ(at(*path.reference, i, PathColumn::kSpeedLimit), 10.0f) << i;
    EXPECT_EQ(at(*path.reference, i, PathColumn::kRedLight), 0.0f) << i;
  }
  EXPECT_NEAR(sample_step(*path.reference, 500), 0.1, 1e-4);
  EXPECT_EQ(path.cost.target, 1.0);
  EXPECT_EQ(path.cost.obstacle, 0.0);
  EXPECT_EQ(path.cost.out_of_bounds, 0.0);  // centred: the corridor (2.3 m) stays inside the 3.5 m lane
}

TEST(RoutePathPlanner, EgoFrameAndLatticeJoinTheLaneFromAnOffsetPose) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-50, 10}, {250, 10}), 0);
  const Scenario scenario = scenario_on(std::move(map), {a});
  const RoutePathPlanner planner(scenario);
  // The ego 1 m right of the lane at x = 20, heading along it: in its own frame the lane is at y = +1.
  const RoutePath path = planner.plan(frame_at({20.0, 9.0, 0.0}, 5.0));
  ASSERT_TRUE(path.reference);
  EXPECT_NEAR(at(*path.reference, 0, PathColumn::kX), 0.0, 1e-6);
  EXPECT_NEAR(at(*path.reference, 0, PathColumn::kY), 0.0, 1e-6);    // the lattice starts at the rear axle
  EXPECT_NEAR(at(*path.reference, 400, PathColumn::kY), 1.0, 1e-2);  // 40 m on, back on the lane
  EXPECT_NEAR(path.cost.lane, 1.0, 1e-9);
}

// A junction: an incoming lane ending at the origin heading +x, a left and a right quarter turn of
// radius 8 m (curvature 0.125 > 0.1) and a straight connector, each to its own outgoing lane; one
// roadblock per connector as in our world's junctions.
struct Junction {
  world::RoadMap map;
  int incoming = 0, left = 0, right = 0, straight_on = 0, left_out = 0, right_out = 0, straight_out = 0;
};

Junction junction(double radius = 8.0, int signal = -1) {
  Junction j;
  j.incoming = add_lane(j.map, straight({-60, 0}, {0, 0}), 0, 12.0);
  j.left = add_lane(j.map, quarter_turn({0, 0}, 0.0, radius, +1), 1, 6.0);
  j.right = add_lane(j.map, quarter_turn({0, 0}, 0.0, radius, -1), 2, 6.0);
  j.straight_on = add_lane(j.map, straight({0, 0}, {2 * radius, 0}), 3, 12.0);
  j.left_out = add_lane(j.map, straight({radius, radius}, {radius, radius + 150}), 4);
  j.right_out = add_lane(j.map, straight({radius, -radius}, {radius, -radius - 150}), 5);
  j.straight_out = add_lane(j.map, straight({2 * radius, 0}, {2 * radius + 150, 0}), 6);
  for (int c : {j.left, j.right, j.straight_on}) {
    j.map.lanes[static_cast<size_t>(c)].is_connector = true;
    link(j.map, j.incoming, c);
  }
  link(j.map, j.left, j.left_out);
  link(j.map, j.right, j.right_out);
  link(j.map, j.straight_on, j.straight_out);
  if (signal >= 0) {
    j.map.signals.resize(static_cast<size_t>(signal) + 1);
    j.map.lanes[static_cast<size_t>(j.straight_on)].signal = signal;
    j.map.lanes[static_cast<size_t>(j.left)].signal = signal;
  }
  return j;
}

// The route through the junction's left (or right) turn, planned 20 m before the junction; the
// path takes exactly the route's lanes.
RoutePath plan_turn(bool left) {
  Junction j = junction();
  const std::vector<int> route =
      left ? std::vector<int>{j.incoming, j.left, j.left_out} : std::vector<int>{j.incoming, j.right, j.right_out};
  const Scenario scenario = scenario_on(std::move(j.map), route);
  RoutePath path = RoutePathPlanner(scenario).plan(frame_at({-20.0, 0.0, 0.0}, 8.0));
  EXPECT_EQ(path.lanes, route);
  return path;
}

TEST(RoutePathPlanner, LeftTurnAtAJunctionTakesTheRoutesConnectorAndSlowsForTheCurve) {
  const RoutePath path = plan_turn(true);
  ASSERT_TRUE(path.reference);
  // 20 m to the junction, 12.6 m of arc, then the outgoing lane heading +y at x = 8 (ego frame x = 28).
  const int far = 1000;
  EXPECT_NEAR(at(*path.reference, far, PathColumn::kX), 28.0, 0.05);
  EXPECT_GT(at(*path.reference, far, PathColumn::kY), 50.0);
  EXPECT_NEAR(at(*path.reference, far, PathColumn::kHeading), kPi / 2, 0.01);
  EXPECT_EQ(at(*path.reference, 10, PathColumn::kSpeedLimit), 12.0f);  // the starting lane's limit
  int first_slow = -1;  // v_max = 3 m/s from the first sample with |κ| > 0.1 to the end (§2.10)
  for (int i = 0; i < kPathSamples && first_slow < 0; ++i)
    if (at(*path.reference, i, PathColumn::kSpeedLimit) == 3.0f) first_slow = i;
  ASSERT_GT(first_slow, 0);
  EXPECT_GT(std::abs(at(*path.reference, first_slow, PathColumn::kCurvature)), 0.1f);
  EXPECT_LE(std::abs(at(*path.reference, first_slow - 1, PathColumn::kCurvature)), 0.1f);
  EXPECT_NEAR(first_slow * 0.1, 20.0, 2.5);  // the curve starts near the junction (the spline rounds its start)
  EXPECT_GT(at(*path.reference, first_slow + 30, PathColumn::kCurvature), 0.1f);  // left: positive
  EXPECT_EQ(at(*path.reference, kPathSamples - 1, PathColumn::kSpeedLimit), 3.0f);
}

TEST(RoutePathPlanner, RightTurnAtAJunctionCurvesRight) {
  const RoutePath path = plan_turn(false);
  ASSERT_TRUE(path.reference);
  EXPECT_NEAR(at(*path.reference, 1000, PathColumn::kX), 28.0, 0.05);
  EXPECT_LT(at(*path.reference, 1000, PathColumn::kY), -50.0);
  EXPECT_NEAR(at(*path.reference, 1000, PathColumn::kHeading), -kPi / 2, 0.01);
  EXPECT_LT(at(*path.reference, 260, PathColumn::kCurvature), -0.1f);  // on the arc: right is negative
}

// Two same-direction lanes: right (y = 0) and left (y = 3.5), neighbours of each other.
struct TwoLanes {
  world::RoadMap map;
  int right = 0, left = 0;
};

TwoLanes two_lanes() {
  TwoLanes t;
  t.right = add_lane(t.map, straight({-50, 0}, {250, 0}), 0);
  t.left = add_lane(t.map, straight({-50, kLaneWidth}, {250, kLaneWidth}), 0);
  t.map.lanes[static_cast<size_t>(t.right)].left = t.left;
  t.map.lanes[static_cast<size_t>(t.left)].right = t.right;
  return t;
}

ObservedAgent parked_car(double x, double y, double speed = 0.0) {
  ObservedAgent car;
  car.type = AgentType::kVehicle;
  car.box = {{x, y, 0.0}, 4.5, 1.9};
  car.velocity = {speed, 0.0};
  return car;
}

TEST(RoutePathPlanner, AParkedCarInTheEgosLaneForcesALaneChange) {
  TwoLanes t = two_lanes();
  const Scenario scenario = scenario_on(std::move(t.map), {t.right});
  const RoutePathPlanner planner(scenario);
  SimulationFrame frame = frame_at({0.0, 0.0, 0.0}, 8.0);
  const RoutePath free_road = planner.plan(frame);
  ASSERT_TRUE(free_road.reference);
  EXPECT_EQ(free_road.lanes, std::vector<int>{t.right});  // nearest lane (cost 0) beats the left (3.5)
  EXPECT_NEAR(at(*free_road.reference, 300, PathColumn::kY), 0.0, 1e-2);

  frame.agents.push_back(parked_car(15.0, 0.0));
  const RoutePath blocked = planner.plan(frame);
  ASSERT_TRUE(blocked.reference);
  EXPECT_EQ(blocked.lanes, std::vector<int>{t.left});
  EXPECT_EQ(blocked.cost.obstacle, 0.0);
  EXPECT_NEAR(at(*blocked.reference, 300, PathColumn::kY), kLaneWidth, 2e-2);

  frame.agents.back() = parked_car(15.0, 0.0, 5.0);  // the same car moving is no static obstacle
  EXPECT_EQ(planner.plan(frame).lanes, std::vector<int>{t.right});
  frame.agents.back() = parked_car(45.0, 0.0);  // a parked car beyond the first 25 m does not count
  EXPECT_EQ(planner.plan(frame).lanes, std::vector<int>{t.right});
}

TEST(RoutePathPlanner, AMovingVehicleNearThePathCancelsItsTargetBonus) {
  TwoLanes t = two_lanes();
  const Scenario scenario = scenario_on(std::move(t.map), {t.right});
  const RoutePathPlanner planner(scenario);
  SimulationFrame frame = frame_at({0.0, 0.0, 0.0}, 8.0);
  frame.agents.push_back(parked_car(8.0, 0.0, 6.0));  // moving, 8 m ahead in the ego's lane
  const RoutePath path = planner.plan(frame);
  ASSERT_TRUE(path.reference);
  // Right lane: 0 - 0 (no target) = 0; left lane: 3.5 - 5 = -1.5 when its first 50 points are
  // >= 5 m from the car. The left lane's corridor passes within 5 m of it too, so both lose the
  // bonus and the nearest lane wins.
  EXPECT_EQ(path.cost.target, 0.0);
  EXPECT_EQ(path.lanes, std::vector<int>{t.right});
}

TEST(RoutePathPlanner, ARedLightOccupiesTheSamplesNearItsConnector) {
  Junction j = junction(12.0, 0);  // the straight connector is 24 m long: 97 points at 0.25 m
  const std::vector<int> route{j.incoming, j.straight_on, j.straight_out};
  const Scenario scenario = scenario_on(std::move(j.map), route);
  const RoutePathPlanner planner(scenario);
  SimulationFrame frame = frame_at({-20.0, 0.0, 0.0}, 8.0);
  frame.lights = {TrafficLight::kRed};
  const RoutePath red = planner.plan(frame);
  ASSERT_TRUE(red.reference);
  EXPECT_TRUE(red.stay_in_lane);  // (Q) any light in the input
  for (int i = 0; i < kPathSamples; i += 5) {
    const double s = 0.1 * i;  // the connector spans s in [20, 44] m on this straight path
    const bool expected = s > 20.0 - 0.5 + 0.01 && s < 44.0 + 0.5 - 0.01;
    const bool clear = s < 20.0 - 0.5 - 0.01 || s > 44.0 + 0.5 + 0.01;
    if (expected) {
      EXPECT_EQ(at(*red.reference, i, PathColumn::kRedLight), 1.0f) << s;
    }
    if (clear) {
      EXPECT_EQ(at(*red.reference, i, PathColumn::kRedLight), 0.0f) << s;
    }
  }
  frame.lights = {TrafficLight::kYellow};  // only red occupies
  const RoutePath yellow = planner.plan(frame);
  ASSERT_TRUE(yellow.reference);
  EXPECT_EQ(yellow.reference->samples.col(static_cast<int>(PathColumn::kRedLight)).sum(), 0.0f);
}

TEST(RoutePathPlanner, ARedConnectorShorterThan80PointsIsIgnored) {
  Junction j = junction(8.0, 0);  // the straight connector: 16 m, 65 points (Q: ignored)
  const std::vector<int> route{j.incoming, j.straight_on, j.straight_out};
  const Scenario scenario = scenario_on(std::move(j.map), route);
  SimulationFrame frame = frame_at({-20.0, 0.0, 0.0}, 8.0);
  frame.lights = {TrafficLight::kRed};
  const RoutePath path = RoutePathPlanner(scenario).plan(frame);
  ASSERT_TRUE(path.reference);
  EXPECT_EQ(path.reference->samples.col(static_cast<int>(PathColumn::kRedLight)).sum(), 0.0f);
}

TEST(RoutePathPlanner, ARouteThatEndsIsPaddedWithItsLastSample) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-50, 0}, {40, 0}), 0);
  const Scenario scenario = scenario_on(std::move(map), {a});
  const RoutePath path = RoutePathPlanner(scenario).plan(frame_at({0.0, 0.0, 0.0}, 5.0));
  ASSERT_TRUE(path.reference);
  // 40 m of lane ahead: 161 points. All four lattice paths cost the same, so the first (target 20)
  // wins: 20 Bézier points, then the polyline from point 21 (160 points). Its knots are every 10th,
  // the last at index 150 = polyline point 151, x = 37.75 m: samples at s = 0 .. 37.7 (Q, Q).
  EXPECT_EQ(path.points.size(), 160u);
  EXPECT_EQ(path.smoothed_samples, 378u);
  const auto last = path.reference->samples.row(377);
  EXPECT_NEAR(last(0), 37.7, 1e-3);
  for (int i = 378; i < kPathSamples; i += 100) EXPECT_EQ(path.reference->samples.row(i), last) << i;
}

TEST(RoutePathPlanner, OffTheRouteByMoreThan5MetresFallsBack) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-50, 0}, {250, 0}), 0);
  const Scenario scenario = scenario_on(std::move(map), {a});
  const RoutePathPlanner planner(scenario);
  // The strip's edge is at y = -1.75: 4.9 m beyond it still plans, 5.1 m does not.
  EXPECT_EQ(planner.plan(frame_at({0.0, -1.75 - 4.9, 0.0}, 5.0)).failure, PathFailure::kNone);
  const RoutePath off = planner.plan(frame_at({0.0, -1.75 - 5.1, 0.0}, 5.0));
  EXPECT_EQ(off.failure, PathFailure::kOffRoute);
  EXPECT_FALSE(off.reference);
  EXPECT_STREQ(path_failure_name(off.failure), "off_route");
}

TEST(RoutePathPlanner, ARouteTooShortToSplineFallsBack) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-2, 0}, {2, 0}), 0);  // 17 points: 2 m behind, 2 m ahead
  const Scenario scenario = scenario_on(std::move(map), {a});
  const RoutePath path = RoutePathPlanner(scenario).plan(frame_at({0.0, 0.0, 0.0}, 5.0));
  EXPECT_EQ(path.failure, PathFailure::kSmoothing);  // 9 points ahead: one knot
  EXPECT_FALSE(path.reference);
}

TEST(RoutePathPlanner, AtTheEndOfTheRouteNoCandidateRemains) {
  world::RoadMap map;
  const int a = add_lane(map, straight({-50, 0}, {0, 0}), 0);
  const Scenario scenario = scenario_on(std::move(map), {a});
  // Past the lane's end (within 5 m of its strip): the nearest point is the last, 1 point remains.
  EXPECT_EQ(RoutePathPlanner(scenario).plan(frame_at({2.0, 0.0, 0.0}, 5.0)).failure, PathFailure::kNoCandidate);
}

TEST(RoutePathPlanner, ARouteLaneOffTheMapIsAnErrorNamingTheScenario) {
  world::RoadMap map;
  add_lane(map, straight({-50, 0}, {50, 0}), 0);
  const Scenario scenario = scenario_on(std::move(map), {0, 7});
  try {
    RoutePathPlanner planner(scenario);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hand_built"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("route lane 7"), std::string::npos) << e.what();
  }
}

TEST(LatticePaths, TargetIndicesFollowThePolylinesPointCount) {
  EXPECT_EQ(lattice_target_indices(82), (std::vector<int>{20, 40, 60, 80}));
  EXPECT_EQ(lattice_target_indices(81), (std::vector<int>{20, 40, 60}));
  EXPECT_EQ(lattice_target_indices(62), (std::vector<int>{20, 40, 60}));
  EXPECT_EQ(lattice_target_indices(61), (std::vector<int>{20, 40}));
  EXPECT_EQ(lattice_target_indices(42), (std::vector<int>{20, 40}));
  EXPECT_EQ(lattice_target_indices(22), std::vector<int>{20});
  EXPECT_EQ(lattice_target_indices(21), std::vector<int>{1});
}

TEST(LatticePaths, BezierStartsAtThePoseAndEndsOnTheTargetWithItsHeading) {
  const std::vector<Vec2> b = bezier_connector({0.0, 0.0, 0.0}, {10.0, 3.0}, kPi / 2, 21);
  ASSERT_EQ(b.size(), 21u);
  EXPECT_NEAR(b.front().x, 0.0, 1e-12);
  EXPECT_NEAR(b.back().x, 10.0, 1e-12);
  EXPECT_NEAR(b.back().y, 3.0, 1e-12);
  EXPECT_NEAR(b[1].y, 0.0, 0.05);                                           // leaves along the start heading (+x)
  EXPECT_NEAR(b[20].x - b[19].x, 0.0, 0.05);                                // arrives along +y
  EXPECT_EQ(bezier_connector({1.0, 2.0, 0.3}, {5, 5}, 0.0, 1).size(), 1u);  // n = 1: the start only
}

TEST(LatticePaths, EachPathsTailSkipsOneMorePointThanTheLast) {
  CandidatePolyline c;
  for (int i = 0; i < 100; ++i) c.points.push_back({0.25 * i, 0.0});
  c.headings.assign(100, 0.0);
  const std::vector<LatticePath> paths = lattice_paths(c, 0, {0.0, 0.0, 0.0});
  ASSERT_EQ(paths.size(), 4u);
  for (size_t j = 0; j < 4; ++j) {
    const size_t target = 20 * (j + 1);
    // target Bézier points, then the original polyline from index target + j + 1 (Q)
    ASSERT_EQ(paths[j].points.size(), target + (100 - (target + j + 1))) << j;
    EXPECT_NEAR(paths[j].points[target].x, 0.25 * static_cast<double>(target + j + 1), 1e-12) << j;
  }
}

TEST(PathCost, CurvatureOfACircleIsItsInverseRadius) {
  std::vector<Vec2> circle;
  for (int i = 0; i < 100; ++i) circle.push_back({20.0 * std::cos(0.01 * i), 20.0 * std::sin(0.01 * i)});
  EXPECT_NEAR(max_curvature(circle), 1.0 / 20.0, 1e-4);
  circle[50] = circle[51];  // one repeated inner point: the central differences still see motion
  EXPECT_FALSE(std::isnan(max_curvature(circle)));
  circle[1] = circle[0];  // repeated at the start: the one-sided difference is 0, numpy gives NaN (Q)
  EXPECT_TRUE(std::isnan(max_curvature(circle)));
}

TEST(PathSmoothing, TheNaturalSplineInterpolatesIsTwiceSmoothAndStraightAtItsEnds) {
  const std::vector<double> knots{0.0, 1.0, 2.5, 3.0, 5.0}, values{0.0, 2.0, -1.0, 0.5, 3.0};
  const NaturalCubicSpline spline(knots, values);
  for (size_t i = 0; i + 1 < knots.size(); ++i) EXPECT_NEAR(spline.at(knots[i]).value, values[i], 1e-12);
  EXPECT_NEAR(spline.at(5.0 - 1e-12).value, 3.0, 1e-9);
  EXPECT_NEAR(spline.at(0.0).second, 0.0, 1e-12);
  EXPECT_NEAR(spline.at(5.0 - 1e-12).second, 0.0, 1e-9);
  for (size_t i = 1; i + 1 < knots.size(); ++i) {  // C1 and C2 at the inner knots
    const auto below = spline.at(knots[i] - 1e-9), above = spline.at(knots[i]);
    EXPECT_NEAR(below.first, above.first, 1e-6) << i;
    EXPECT_NEAR(below.second, above.second, 1e-6) << i;
  }
  EXPECT_THROW(NaturalCubicSpline({0.0, 1.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
}

TEST(PathSmoothing, OnlyEveryTenthPointIsAKnot) {
  std::vector<Vec2> points;
  for (int i = 0; i < 25; ++i) points.push_back({0.25 * i, 0.0});  // knots at 0, 10, 20: s up to 5 m
  const auto samples = smooth_path(points, kPathSamples);
  ASSERT_TRUE(samples);
  EXPECT_EQ(samples->size(), 50u);  // s = 0 .. 4.9: the last 4 points (Q) are lost
  EXPECT_FALSE(smooth_path(std::vector<Vec2>(points.begin(), points.begin() + 10), kPathSamples));
}

TEST(BufferedPath, SquareCapsReachTheCornersBeyondTheEnds) {
  const BufferedPath corridor({{0.0, 0.0}, {10.0, 0.0}}, 1.0);
  const auto tiny = [](double x, double y) { return OrientedBox{{x, y, 0.0}, 0.02, 0.02}; };
  EXPECT_TRUE(corridor.intersects(tiny(10.9, 0.9)));  // in the square cap, outside a round one
  EXPECT_TRUE(corridor.intersects(tiny(-0.9, -0.9)));
  EXPECT_FALSE(corridor.intersects(tiny(11.1, 0.0)));
  EXPECT_FALSE(corridor.intersects(tiny(5.0, 1.1)));
  EXPECT_TRUE(corridor.intersects(tiny(5.0, 0.99)));
  EXPECT_NEAR(corridor.distance(tiny(5.0, 4.01)), 3.0, 1e-9);
  EXPECT_NEAR(corridor.distance(tiny(14.01, 0.0)), 3.0, 1e-9);
  EXPECT_TRUE(corridor.intersects_line({{3.0, 5.0}, {3.0, 0.95}}));
  EXPECT_FALSE(corridor.intersects_line({{3.0, 5.0}, {3.0, 1.05}}));
  EXPECT_TRUE(corridor.intersects_line({{-5.0, 3.0}, {5.0, -3.0}}));  // crosses the middle
}

}  // namespace
}  // namespace up::sim
