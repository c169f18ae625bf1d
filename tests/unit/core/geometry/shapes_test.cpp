// The closed-loop simulator's plane shapes with known answers: vector arithmetic, box corners, the
// separating-axis box test, segment against box, point in polygon, convex hull and the
// point-to-segment distance.
#include "core/simulation/scenario/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace up::sim {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_point(Vec2 got, double x, double y) {
  EXPECT_NEAR(got.x, x, 1e-12);
  EXPECT_NEAR(got.y, y, 1e-12);
}

TEST(Vec2, Arithmetic) {
  const Vec2 a{3.0, 4.0}, b{1.0, -2.0};
  expect_point(a + b, 4.0, 2.0);
  expect_point(a - b, 2.0, 6.0);
  expect_point(2.0 * a, 6.0, 8.0);
  EXPECT_EQ(dot(a, b), -5.0);
  EXPECT_EQ(cross(a, b), -10.0);  // b is clockwise of a
  EXPECT_EQ(norm(a), 5.0);
}

TEST(OrientedBox, CornersFrontLeftFirst) {
  const OrientedBox box{{1.0, 2.0, 0.0}, 4.0, 2.0};
  const auto c = box.corners();
  expect_point(c[0], 3.0, 3.0);   // front-left
  expect_point(c[1], 3.0, 1.0);   // front-right
  expect_point(c[2], -1.0, 1.0);  // rear-right
  expect_point(c[3], -1.0, 3.0);  // rear-left
  const auto turned = OrientedBox{{0.0, 0.0, kPi / 2}, 4.0, 2.0}.corners();
  expect_point(turned[0], -1.0, 2.0);
  expect_point(turned[2], 1.0, -2.0);
}

TEST(OrientedBox, SeparatingAxisTest) {
  const OrientedBox square{{0.0, 0.0, 0.0}, 2.0, 2.0};
  EXPECT_TRUE(boxes_intersect(square, {{1.5, 0.5, 0.0}, 2.0, 2.0}));
  EXPECT_FALSE(boxes_intersect(square, {{2.5, 0.0, 0.0}, 2.0, 2.0}));
  EXPECT_TRUE(boxes_intersect(square, {{2.0, 0.0, 0.0}, 2.0, 2.0}));  // touching edges count
  // A diamond off the corner: the axis-aligned bounds overlap, the boxes do not.
  EXPECT_FALSE(boxes_intersect(square, {{2.0, 2.0, kPi / 4}, 2.0, 2.0}));
  EXPECT_TRUE(boxes_intersect(square, {{1.6, 1.6, kPi / 4}, 2.0, 2.0}));
  EXPECT_TRUE(boxes_intersect(square, {{0.0, 0.0, 0.3}, 0.5, 0.5}));  // one inside the other
}

TEST(OrientedBox, SegmentAgainstBox) {
  const OrientedBox square{{0.0, 0.0, 0.0}, 2.0, 2.0};
  EXPECT_TRUE(segment_intersects_box({-5.0, 0.0}, {5.0, 0.0}, square));   // through, ends outside
  EXPECT_FALSE(segment_intersects_box({-5.0, 2.0}, {5.0, 2.0}, square));  // passes above
  EXPECT_TRUE(segment_intersects_box({0.0, 0.0}, {0.5, 0.0}, square));    // inside
  EXPECT_TRUE(segment_intersects_box({1.0, 1.0}, {3.0, 3.0}, square));    // from a corner
  EXPECT_FALSE(segment_intersects_box({1.5, 0.0}, {3.0, 0.0}, square));
}

TEST(Polygon, PointInPolygonEvenOdd) {
  const Polygon l{{0.0, 0.0}, {4.0, 0.0}, {4.0, 1.0}, {1.0, 1.0}, {1.0, 4.0}, {0.0, 4.0}};  // concave
  EXPECT_TRUE(point_in_polygon({0.5, 3.0}, l));
  EXPECT_TRUE(point_in_polygon({3.0, 0.5}, l));
  EXPECT_FALSE(point_in_polygon({3.0, 3.0}, l));  // in the notch
  EXPECT_FALSE(point_in_polygon({5.0, 0.5}, l));
}

TEST(Polygon, ConvexHullCounterClockwise) {
  const Polygon hull = convex_hull({{4.0, 4.0}, {0.0, 0.0}, {2.0, 1.0}, {4.0, 0.0}, {2.0, 0.0}, {0.0, 4.0}});
  ASSERT_EQ(hull.size(), 4u);  // the inner point and the collinear edge point are dropped
  expect_point(hull[0], 0.0, 0.0);
  expect_point(hull[1], 4.0, 0.0);
  expect_point(hull[2], 4.0, 4.0);
  expect_point(hull[3], 0.0, 4.0);
  EXPECT_EQ(convex_hull({{1.0, 1.0}, {0.0, 0.0}}).size(), 2u);
}

TEST(Polygon, PointSegmentDistance) {
  EXPECT_EQ(point_segment_distance({0.0, 3.0}, {-1.0, 0.0}, {1.0, 0.0}), 3.0);
  EXPECT_EQ(point_segment_distance({4.0, 4.0}, {-1.0, 0.0}, {1.0, 0.0}), 5.0);  // to the end
  EXPECT_EQ(point_segment_distance({3.0, 4.0}, {0.0, 0.0}, {0.0, 0.0}), 5.0);   // a point segment
}

}  // namespace
}  // namespace up::sim
