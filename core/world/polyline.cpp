#include "core/world/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace up::world {

Polyline::Polyline(std::vector<Vec2> points) : points_(std::move(points)) {
  if (points_.size() < 2) throw std::invalid_argument("Polyline: needs at least 2 points");
  arc_.resize(points_.size());
  arc_[0] = 0.0;
  for (size_t i = 1; i < points_.size(); ++i) arc_[i] = arc_[i - 1] + (points_[i] - points_[i - 1]).norm();
  if (arc_.back() <= 0.0) throw std::invalid_argument("Polyline: zero length");
  segment_heading_.resize(points_.size() - 1);
  segment_direction_.resize(points_.size() - 1);
  for (size_t i = 0; i + 1 < points_.size(); ++i) {
    const Vec2 d = points_[i + 1] - points_[i];
    const double span = arc_[i + 1] - arc_[i];
    segment_heading_[i] = std::atan2(d.y(), d.x());
    segment_direction_[i] = span > 0 ? Vec2(d / span) : Vec2::Zero();
  }
}

size_t Polyline::segment_at(double s) const {
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  const size_t i = it == arc_.begin() ? 1 : static_cast<size_t>(it - arc_.begin());
  return std::min(i, points_.size() - 1) - 1;  // segment [i, i+1]
}

Vec2 Polyline::point_at(double s) const {
  s = std::clamp(s, 0.0, length());
  const size_t i = segment_at(s);
  const double span = arc_[i + 1] - arc_[i];
  const double t = span > 0 ? (s - arc_[i]) / span : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Polyline::heading_at(double s) const { return segment_heading_[segment_at(std::clamp(s, 0.0, length()))]; }

Polyline::Pose Polyline::pose_at(double s) const {
  s = std::clamp(s, 0.0, length());
  const size_t i = segment_at(s);
  const double span = arc_[i + 1] - arc_[i];
  return {points_[i] + (span > 0 ? (s - arc_[i]) / span : 0.0) * (points_[i + 1] - points_[i]), segment_direction_[i],
          segment_heading_[i]};
}

void Polyline::translate(const Vec2& offset) {
  for (Vec2& p : points_) p += offset;
}

void Polyline::project(const Vec2& p, double& s, double& lateral) const {
  double best = std::numeric_limits<double>::max();
  for (size_t i = 0; i + 1 < points_.size(); ++i) {
    const Vec2 d = points_[i + 1] - points_[i];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - points_[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q = points_[i] + t * d;
    const double dist = (p - q).squaredNorm();
    if (dist < best) {
      best = dist;
      s = arc_[i] + t * std::sqrt(len2);
      const double cross = d.x() * (p.y() - points_[i].y()) - d.y() * (p.x() - points_[i].x());
      lateral = (cross >= 0 ? 1.0 : -1.0) * std::sqrt(dist);
    }
  }
}

double Polyline::distance_to(const Vec2& p) const {
  double s = 0, lateral = 0;
  project(p, s, lateral);
  return std::abs(lateral);
}

}  // namespace up::world
