#include "core/simulation/scenario/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace up::sim {

double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

std::array<Vec2, 4> OrientedBox::corners() const {
  const Vec2 forward{std::cos(center.heading), std::sin(center.heading)};
  const Vec2 left{-forward.y, forward.x};
  const Vec2 c = center.position();
  const Vec2 f = (0.5 * length) * forward;
  const Vec2 l = (0.5 * width) * left;
  return {c + f + l, c + f - l, c - f - l, c - f + l};
}

namespace {

// Projects the corners on `axis` and returns [min, max].
std::pair<double, double> project_onto(const std::array<Vec2, 4>& corners, Vec2 axis) {
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Vec2& c : corners) {
    const double v = dot(c, axis);
    low = std::min(low, v);
    high = std::max(high, v);
  }
  return {low, high};
}

bool segments_intersect(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  const double d1 = cross(q - p, a - p), d2 = cross(q - p, b - p);
  const double d3 = cross(b - a, p - a), d4 = cross(b - a, q - a);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on_segment = [](Vec2 s, Vec2 e, Vec2 r) {
    return std::min(s.x, e.x) <= r.x && r.x <= std::max(s.x, e.x) && std::min(s.y, e.y) <= r.y &&
           r.y <= std::max(s.y, e.y);
  };
  return (d1 == 0 && on_segment(p, q, a)) || (d2 == 0 && on_segment(p, q, b)) || (d3 == 0 && on_segment(a, b, p)) ||
         (d4 == 0 && on_segment(a, b, q));
}

bool point_in_box(Vec2 p, const OrientedBox& box) {
  const Vec2 d = p - box.center.position();
  const Vec2 forward{std::cos(box.center.heading), std::sin(box.center.heading)};
  return std::abs(dot(d, forward)) <= 0.5 * box.length && std::abs(cross(forward, d)) <= 0.5 * box.width;
}

}  // namespace

bool boxes_intersect(const OrientedBox& a, const OrientedBox& b) {
  const auto ca = a.corners(), cb = b.corners();
  for (const OrientedBox* box : {&a, &b}) {
    const Vec2 forward{std::cos(box->center.heading), std::sin(box->center.heading)};
    for (Vec2 axis : {forward, Vec2{-forward.y, forward.x}}) {
      const auto [a_low, a_high] = project_onto(ca, axis);
      const auto [b_low, b_high] = project_onto(cb, axis);
      if (a_high < b_low || b_high < a_low) return false;
    }
  }
  return true;
}

bool segment_intersects_box(Vec2 p, Vec2 q, const OrientedBox& box) {
  if (point_in_box(p, box) || point_in_box(q, box)) return true;
  const auto c = box.corners();
  for (int i = 0; i < 4; ++i)
    if (segments_intersect(p, q, c[i], c[(i + 1) % 4])) return true;
  return false;
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return norm(p - (a + t * ab));
}

double box_distance(const OrientedBox& a, const OrientedBox& b) {
  if (boxes_intersect(a, b)) return 0.0;
  // Two disjoint convex polygons: the distance is attained between a vertex and an edge.
  const auto ca = a.corners(), cb = b.corners();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, point_segment_distance(ca[i], cb[j], cb[(j + 1) % 4]));
      best = std::min(best, point_segment_distance(cb[i], ca[j], ca[(j + 1) % 4]));
    }
  return best;
}

Polygon convex_hull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (points.size() < 3) return points;
  Polygon hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

bool point_in_polygon(Vec2 p, const Polygon& polygon) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

Polyline::Polyline(std::vector<Vec2> points) : points_(std::move(points)) {
  if (points_.size() < 2) throw std::invalid_argument("Polyline: needs at least 2 points");
  arc_.resize(points_.size());
  arc_[0] = 0.0;
  for (size_t i = 1; i < points_.size(); ++i) arc_[i] = arc_[i - 1] + norm(points_[i] - points_[i - 1]);
  if (length() <= 0.0) throw std::invalid_argument("Polyline: all points coincide");
}

Polyline::Projection Polyline::project(Vec2 p) const { return project(p, 0.0, length()); }

Polyline::Projection Polyline::project(Vec2 p, double s_low, double s_high) const {
  // Squared distances while searching; one square root for the winner.
  double best_d2 = std::numeric_limits<double>::infinity();
  size_t best_i = 0;
  double best_t = 0.0;
  const auto first = std::upper_bound(arc_.begin(), arc_.end(), s_low);
  const size_t begin = static_cast<size_t>(std::max<std::ptrdiff_t>(first - arc_.begin() - 1, 0));
  for (size_t i = begin; i + 1 < points_.size() && arc_[i] <= s_high; ++i) {
    const double seg = arc_[i + 1] - arc_[i];
    if (seg <= 0.0) continue;
    const Vec2 a = points_[i], ab = points_[i + 1] - a;
    const double t = std::clamp(dot(p - a, ab) / (seg * seg), 0.0, 1.0);
    const Vec2 d = p - (a + t * ab);
    const double d2 = dot(d, d);
    if (d2 < best_d2) {
      best_d2 = d2;
      best_i = i;
      best_t = t;
    }
  }
  Projection best;
  const double seg = arc_[best_i + 1] - arc_[best_i];
  best.distance = std::sqrt(best_d2);
  best.s = arc_[best_i] + best_t * seg;
  // Signed lateral: beyond the ends, keep the along-path component out of it.
  best.lateral = cross(points_[best_i + 1] - points_[best_i], p - points_[best_i]) / seg;
  return best;
}

Pose Polyline::pose_at(double s) const {
  s = std::clamp(s, 0.0, length());
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(it - arc_.begin() - 1, 0));
  if (i + 1 >= points_.size()) i = points_.size() - 2;
  while (i > 0 && arc_[i + 1] - arc_[i] <= 0.0) --i;
  const double seg = arc_[i + 1] - arc_[i];
  const double t = seg > 0.0 ? (s - arc_[i]) / seg : 0.0;
  const Vec2 a = points_[i], b = points_[i + 1];
  const Vec2 p = a + t * (b - a);
  return {p.x, p.y, std::atan2(b.y - a.y, b.x - a.x)};
}

Polyline Polyline::offset(double offset) const {
  std::vector<Vec2> shifted(points_.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i == 0 ? 1 : i;
    const Vec2 d = points_[b] - points_[a];
    const double n = norm(d);
    shifted[i] = points_[i] + (offset / n) * Vec2{-d.y, d.x};
  }
  return Polyline(std::move(shifted));
}

}  // namespace up::sim
