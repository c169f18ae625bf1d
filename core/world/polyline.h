// A 2-D polyline parameterised by arc length s: lane centrelines, crosswalk rings, routes.
// Points are in world metres (double: real datasets have UTM-sized coordinates).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace up::world {

using Vec2 = Eigen::Vector2d;

class Polyline {
 public:
  Polyline() = default;
  explicit Polyline(std::vector<Vec2> points);  // at least 2 distinct points

  const std::vector<Vec2>& points() const { return points_; }
  double length() const { return arc_.empty() ? 0.0 : arc_.back(); }

  Vec2 point_at(double s) const;      // clamped to [0, length]
  double heading_at(double s) const;  // direction of the segment containing s
  // point_at, heading_at and the segment's unit direction with one lookup (the simulator's hot path).
  struct Pose {
    Vec2 point;
    Vec2 direction;
    double heading = 0;
  };
  Pose pose_at(double s) const;
  void translate(const Vec2& offset);  // moves every point; lengths and headings are unchanged
  // Arc length of the closest point and the signed lateral offset (left positive).
  void project(const Vec2& p, double& s, double& lateral) const;
  double distance_to(const Vec2& p) const;  // distance from p to the nearest point on the line

 private:
  size_t segment_at(double s) const;
  std::vector<Vec2> points_;
  std::vector<double> arc_;              // arc_[i] = length from points_[0] to points_[i]
  std::vector<double> segment_heading_;  // (n−1): atan2 of segment i
  std::vector<Vec2> segment_direction_;  // (n−1): unit vector of segment i (0 for a repeated point)
};

}  // namespace up::world
