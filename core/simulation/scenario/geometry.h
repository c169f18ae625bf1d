// Plane geometry for the closed-loop simulator: points, poses, oriented boxes, convex polygons and
// polylines with arc-length projection. Everything is in metres and radians in one global frame.
// This is the small subset of shapely that nuPlan's metrics use (intersects, distance, contains,
// project/interpolate along a baseline), written for convex boxes and piecewise-linear paths.
#pragma once

#include <array>
#include <vector>

namespace up::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
double dot(Vec2 a, Vec2 b);
double cross(Vec2 a, Vec2 b);
double norm(Vec2 a);

struct Pose {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  Vec2 position() const { return {x, y}; }
};

// A rectangle: centre, heading of its length axis, full length and width.
struct OrientedBox {
  Pose center;
  double length = 0.0;
  double width = 0.0;
  // Corners in order front-left, front-right, rear-right, rear-left.
  std::array<Vec2, 4> corners() const;
};

using Polygon = std::vector<Vec2>;  // a simple polygon, vertices in order, not closed

bool boxes_intersect(const OrientedBox& a, const OrientedBox& b);  // separating-axis test
bool segment_intersects_box(Vec2 p, Vec2 q, const OrientedBox& box);
double box_distance(const OrientedBox& a, const OrientedBox& b);  // 0 when they intersect
bool point_in_polygon(Vec2 p, const Polygon& polygon);            // even-odd rule
Polygon convex_hull(std::vector<Vec2> points);                    // counter-clockwise (Andrew's monotone chain)
double point_segment_distance(Vec2 p, Vec2 a, Vec2 b);

// A piecewise-linear path with cumulative arc length. Headings come from the segments.
class Polyline {
 public:
  Polyline() = default;
  explicit Polyline(std::vector<Vec2> points);  // needs >= 2 distinct points

  const std::vector<Vec2>& points() const { return points_; }
  double length() const { return arc_.empty() ? 0.0 : arc_.back(); }

  struct Projection {
    double s = 0.0;         // arc length of the closest point, clamped to [0, length]
    double lateral = 0.0;   // signed distance, positive = left of the direction of travel
    double distance = 0.0;  // unsigned distance to the closest point
  };
  Projection project(Vec2 p) const;
  // The same, searching only the segments that overlap arc lengths [s_low, s_high].
  Projection project(Vec2 p, double s_low, double s_high) const;
  Pose pose_at(double s) const;  // clamped to [0, length]
  // The same path shifted sideways by `offset` (positive = left), headings kept.
  Polyline offset(double offset) const;

 private:
  std::vector<Vec2> points_;
  std::vector<double> arc_;  // (N,) cumulative arc length, arc_[0] = 0
};

}  // namespace up::sim
