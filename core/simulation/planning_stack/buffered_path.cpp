#include "core/simulation/planning_stack/buffered_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace up::sim {
namespace {

constexpr size_t kChunkSegments = 8;

bool segments_cross(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  const double d1 = cross(q - p, a - p), d2 = cross(q - p, b - p);
  const double d3 = cross(b - a, p - a), d4 = cross(b - a, q - a);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

double segment_distance(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  if (segments_cross(p, q, a, b)) return 0.0;
  return std::min({point_segment_distance(p, a, b), point_segment_distance(q, a, b), point_segment_distance(a, p, q),
                   point_segment_distance(b, p, q)});
}

// The square cap beyond `end`: half_width long in `direction`, 2·half_width wide.
OrientedBox cap_box(Vec2 end, Vec2 direction, double half_width) {
  const double n = norm(direction);
  const Vec2 u = (1.0 / n) * direction;
  const Vec2 c = end + (0.5 * half_width) * u;
  return {{c.x, c.y, std::atan2(u.y, u.x)}, half_width, 2.0 * half_width};
}

// Whether segment ab lies wholly on the far side of one edge of the axis-aligned box [low, high].
bool misses_bounds(Vec2 a, Vec2 b, Vec2 low, Vec2 high) {
  return (a.x < low.x && b.x < low.x) || (a.x > high.x && b.x > high.x) || (a.y < low.y && b.y < low.y) ||
         (a.y > high.y && b.y > high.y);
}

// Whether the axis-aligned boxes [low, high] and the box's bounds overlap.
bool bounds_overlap(Vec2 low, Vec2 high, const OrientedBox& box) {
  const auto c = box.corners();
  Vec2 b_low = c[0], b_high = c[0];
  for (const Vec2& v : c) {
    b_low = {std::min(b_low.x, v.x), std::min(b_low.y, v.y)};
    b_high = {std::max(b_high.x, v.x), std::max(b_high.y, v.y)};
  }
  return !(b_high.x < low.x || b_high.y < low.y || b_low.x > high.x || b_low.y > high.y);
}

}  // namespace

BufferedPath::BufferedPath(std::vector<Vec2> points, double half_width)
    : points_(std::move(points)), half_width_(half_width) {
  const size_t n = points_.size();
  if (n < 2 || norm(points_[n - 1] - points_[0]) == 0.0)
    throw std::invalid_argument("BufferedPath: needs at least 2 points, not all equal");
  size_t second = 1, second_last = n - 2;  // the nearest points that differ from the ends
  while (norm(points_[second] - points_[0]) == 0.0) ++second;
  while (norm(points_[second_last] - points_[n - 1]) == 0.0) --second_last;
  for (auto [cap, end, inner] : {std::tuple{&start_cap_, points_[0], points_[second]},
                                 std::tuple{&end_cap_, points_[n - 1], points_[second_last]}}) {
    cap->box = cap_box(end, end - inner, half_width_);
    const auto corners = cap->box.corners();
    cap->low = cap->high = corners[0];
    for (const Vec2& c : corners) {
      cap->low = {std::min(cap->low.x, c.x), std::min(cap->low.y, c.y)};
      cap->high = {std::max(cap->high.x, c.x), std::max(cap->high.y, c.y)};
    }
  }
  for (size_t first = 0; first + 1 < n; first += kChunkSegments) {
    Chunk chunk{first, std::min(first + kChunkSegments, n - 1), points_[first], points_[first]};
    for (size_t i = first; i <= chunk.last; ++i) {
      chunk.low = {std::min(chunk.low.x, points_[i].x), std::min(chunk.low.y, points_[i].y)};
      chunk.high = {std::max(chunk.high.x, points_[i].x), std::max(chunk.high.y, points_[i].y)};
    }
    chunk.low = chunk.low - Vec2{half_width_, half_width_};
    chunk.high = chunk.high + Vec2{half_width_, half_width_};
    chunks_.push_back(chunk);
  }
  low_ = start_cap_.low;
  high_ = start_cap_.high;
  const auto grow = [&](Vec2 low, Vec2 high) {
    low_ = {std::min(low_.x, low.x), std::min(low_.y, low.y)};
    high_ = {std::max(high_.x, high.x), std::max(high_.y, high.y)};
  };
  grow(end_cap_.low, end_cap_.high);
  for (const Chunk& c : chunks_) grow(c.low, c.high);
}

double BufferedPath::segment_box_distance(size_t segment, const OrientedBox& box) const {
  const Vec2 p = points_[segment], q = points_[segment + 1];
  if (segment_intersects_box(p, q, box)) return 0.0;
  const auto c = box.corners();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
    best = std::min({best, point_segment_distance(c[i], p, q), point_segment_distance(p, c[i], c[(i + 1) % 4]),
                     point_segment_distance(q, c[i], c[(i + 1) % 4])});
  return best;
}

bool BufferedPath::segment_hits_cap(Vec2 a, Vec2 b, const Cap& cap) const {
  return !misses_bounds(a, b, cap.low, cap.high) && segment_intersects_box(a, b, cap.box);
}

bool BufferedPath::intersects(const OrientedBox& box) const {
  if (boxes_intersect(start_cap_.box, box) || boxes_intersect(end_cap_.box, box)) return true;
  for (const Chunk& chunk : chunks_) {
    if (!bounds_overlap(chunk.low, chunk.high, box)) continue;
    for (size_t s = chunk.first; s < chunk.last; ++s)
      if (segment_box_distance(s, box) <= half_width_) return true;
  }
  return false;
}

double BufferedPath::distance(const OrientedBox& box) const {
  double best = std::min(box_distance(start_cap_.box, box), box_distance(end_cap_.box, box));
  for (size_t s = 0; s + 1 < points_.size() && best > 0.0; ++s)
    best = std::min(best, std::max(0.0, segment_box_distance(s, box) - half_width_));
  return best;
}

bool BufferedPath::intersects_line(const std::vector<Vec2>& line) const {
  for (size_t k = 0; k + 1 < line.size(); ++k) {
    const Vec2 a = line[k], b = line[k + 1];
    if (misses_bounds(a, b, low_, high_)) continue;
    if (segment_hits_cap(a, b, start_cap_) || segment_hits_cap(a, b, end_cap_)) return true;
    for (const Chunk& chunk : chunks_) {
      if (misses_bounds(a, b, chunk.low, chunk.high)) continue;
      for (size_t s = chunk.first; s < chunk.last; ++s)
        if (segment_distance(points_[s], points_[s + 1], a, b) <= half_width_) return true;
    }
  }
  return false;
}

}  // namespace up::sim
