// The two polylines of today's geometry stacks on paths with known answers: world::Polyline (lane
// centrelines of the synthetic world) and sim::Polyline (baselines of the closed-loop simulator).
// The L-shaped path runs (0,0) -> (10,0) -> (10,5): 15 m, heading 0 then π/2.
#include "core/world/polyline.h"

#include "core/simulation/scenario/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace up {
namespace {

constexpr double kPi = std::numbers::pi;

world::Polyline world_l_path() { return world::Polyline({{0.0, 0.0}, {10.0, 0.0}, {10.0, 5.0}}); }
sim::Polyline sim_l_path() { return sim::Polyline({{0.0, 0.0}, {10.0, 0.0}, {10.0, 5.0}}); }

TEST(WorldPolyline, PointAndHeadingAlongTheArc) {
  const world::Polyline path = world_l_path();
  EXPECT_DOUBLE_EQ(path.length(), 15.0);
  EXPECT_EQ(path.point_at(5.0), world::Vec2(5.0, 0.0));
  EXPECT_EQ(path.point_at(12.0), world::Vec2(10.0, 2.0));
  EXPECT_EQ(path.point_at(-1.0), world::Vec2(0.0, 0.0));   // clamped to the start
  EXPECT_EQ(path.point_at(20.0), world::Vec2(10.0, 5.0));  // clamped to the end
  EXPECT_EQ(path.heading_at(5.0), 0.0);
  EXPECT_DOUBLE_EQ(path.heading_at(10.0), kPi / 2);  // a vertex belongs to the segment it starts
  EXPECT_DOUBLE_EQ(path.heading_at(15.0), kPi / 2);
  const world::Polyline::Pose pose = path.pose_at(12.0);
  EXPECT_EQ(pose.point, world::Vec2(10.0, 2.0));
  EXPECT_NEAR(pose.direction.x(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(pose.direction.y(), 1.0);
  EXPECT_DOUBLE_EQ(pose.heading, kPi / 2);
}

TEST(WorldPolyline, ProjectGivesArcLengthAndSignedOffset) {
  const world::Polyline path = world_l_path();
  double s = 0, lateral = 0;
  path.project({5.0, 2.0}, s, lateral);
  EXPECT_DOUBLE_EQ(s, 5.0);
  EXPECT_DOUBLE_EQ(lateral, 2.0);  // left of travel
  path.project({5.0, -2.0}, s, lateral);
  EXPECT_DOUBLE_EQ(lateral, -2.0);
  path.project({12.0, 2.0}, s, lateral);  // beside the second segment, on its right
  EXPECT_DOUBLE_EQ(s, 12.0);
  EXPECT_DOUBLE_EQ(lateral, -2.0);
  path.project({-3.0, 4.0}, s, lateral);  // before the start: the distance to the first point
  EXPECT_DOUBLE_EQ(s, 0.0);
  EXPECT_DOUBLE_EQ(lateral, 5.0);
  EXPECT_DOUBLE_EQ(path.distance_to({-3.0, 4.0}), 5.0);
  EXPECT_DOUBLE_EQ(path.distance_to({10.0, 8.0}), 3.0);
}

TEST(WorldPolyline, TranslateKeepsLengthAndHeadings) {
  world::Polyline path = world_l_path();
  path.translate({100.0, -50.0});
  EXPECT_DOUBLE_EQ(path.length(), 15.0);
  EXPECT_EQ(path.point_at(12.0), world::Vec2(110.0, -48.0));
  EXPECT_DOUBLE_EQ(path.heading_at(12.0), kPi / 2);
}

TEST(WorldPolyline, RepeatedPointIsSkipped) {
  const world::Polyline path({{0.0, 0.0}, {5.0, 0.0}, {5.0, 0.0}, {10.0, 0.0}});
  EXPECT_DOUBLE_EQ(path.length(), 10.0);
  EXPECT_EQ(path.point_at(5.0), world::Vec2(5.0, 0.0));
  EXPECT_EQ(path.heading_at(5.0), 0.0);
  EXPECT_EQ(path.point_at(7.5), world::Vec2(7.5, 0.0));
}

TEST(WorldPolyline, RejectsTooFewOrCoincidentPoints) {
  EXPECT_THROW(world::Polyline({{1.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(world::Polyline({{1.0, 1.0}, {1.0, 1.0}}), std::invalid_argument);
}

TEST(SimPolyline, PoseAlongTheArc) {
  const sim::Polyline path = sim_l_path();
  EXPECT_DOUBLE_EQ(path.length(), 15.0);
  const sim::Pose mid = path.pose_at(12.0);
  EXPECT_EQ(mid.x, 10.0);
  EXPECT_EQ(mid.y, 2.0);
  EXPECT_DOUBLE_EQ(mid.heading, kPi / 2);
  const sim::Pose start = path.pose_at(-1.0), end = path.pose_at(20.0);  // clamped
  EXPECT_EQ(start.x, 0.0);
  EXPECT_EQ(start.heading, 0.0);
  EXPECT_EQ(end.y, 5.0);
  EXPECT_DOUBLE_EQ(end.heading, kPi / 2);
  EXPECT_DOUBLE_EQ(path.pose_at(10.0).heading, kPi / 2);  // a vertex belongs to the segment it starts
}

TEST(SimPolyline, ProjectGivesArcLengthSignedOffsetAndDistance) {
  const sim::Polyline path = sim_l_path();
  sim::Polyline::Projection p = path.project({5.0, 2.0});
  EXPECT_DOUBLE_EQ(p.s, 5.0);
  EXPECT_DOUBLE_EQ(p.lateral, 2.0);
  EXPECT_DOUBLE_EQ(p.distance, 2.0);
  p = path.project({12.0, 2.0});
  EXPECT_DOUBLE_EQ(p.s, 12.0);
  EXPECT_DOUBLE_EQ(p.lateral, -2.0);
  p = path.project({-3.0, 4.0});  // before the start: lateral is the perpendicular part only
  EXPECT_DOUBLE_EQ(p.s, 0.0);
  EXPECT_DOUBLE_EQ(p.lateral, 4.0);
  EXPECT_DOUBLE_EQ(p.distance, 5.0);
}

TEST(SimPolyline, ProjectWithinAnArcWindow) {
  // A U: out along y = 0, back along y = 4. The point is nearer the outward leg.
  const sim::Polyline u({{0.0, 0.0}, {10.0, 0.0}, {10.0, 4.0}, {0.0, 4.0}});
  EXPECT_DOUBLE_EQ(u.project({2.0, 1.5}).s, 2.0);
  const sim::Polyline::Projection back = u.project({2.0, 1.5}, 20.0, 24.0);
  EXPECT_DOUBLE_EQ(back.s, 22.0);
  EXPECT_DOUBLE_EQ(back.distance, 2.5);
  EXPECT_DOUBLE_EQ(back.lateral, 2.5);  // travelling -x, left is -y
}

TEST(SimPolyline, OffsetShiftsSideways) {
  const sim::Polyline line({{0.0, 0.0}, {10.0, 0.0}});
  const sim::Polyline left = line.offset(2.0), right = line.offset(-2.0);
  EXPECT_EQ(left.points()[0].y, 2.0);
  EXPECT_EQ(left.points()[1].y, 2.0);
  EXPECT_EQ(right.points()[1].y, -2.0);
  EXPECT_EQ(right.points()[1].x, 10.0);
}

TEST(SimPolyline, TrailingRepeatedPointKeepsTheLastHeading) {
  const sim::Polyline path({{0.0, 0.0}, {0.0, 10.0}, {0.0, 10.0}});
  EXPECT_DOUBLE_EQ(path.pose_at(10.0).heading, kPi / 2);
  EXPECT_DOUBLE_EQ(path.project({1.0, 12.0}).s, 10.0);
}

TEST(SimPolyline, RejectsTooFewOrCoincidentPoints) {
  EXPECT_THROW(sim::Polyline({{1.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(sim::Polyline({{1.0, 1.0}, {1.0, 1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace up
