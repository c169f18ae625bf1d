#include "core/simulation/scenario/road_map.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace up::sim {

namespace {

Vec2 from_world(const world::Vec2& p) { return {p.x(), p.y()}; }

Polyline baseline_of(const world::Lane& lane) {
  std::vector<Vec2> points;
  for (const world::Vec2& p : lane.centerline.points()) points.push_back(from_world(p));
  return Polyline(std::move(points));
}

// The convex hull of every connector's strip (both edges at every centreline vertex); none
// without connectors (a straight road).
std::vector<Polygon> junction_polygons(const std::vector<Lane>& lanes) {
  std::vector<Vec2> edges;
  for (const Lane& lane : lanes) {
    if (!lane.is_connector) continue;
    const double length = lane.baseline.length();
    const size_t n = lane.baseline.points().size();
    for (size_t k = 0; k < n; ++k) {
      const Pose p = lane.baseline.pose_at(length * static_cast<double>(k) / static_cast<double>(n - 1));
      const Vec2 left{-std::sin(p.heading), std::cos(p.heading)};
      edges.push_back(p.position() + (0.5 * lane.width) * left);
      edges.push_back(p.position() - (0.5 * lane.width) * left);
    }
  }
  if (edges.size() < 3) return {};
  return {convex_hull(std::move(edges))};
}

}  // namespace

RoadMap::RoadMap(world::RoadMap map, double lane_width) : world_(std::move(map)) {
  if (!(lane_width > 0.0))
    throw std::invalid_argument("RoadMap: lane width must be > 0, got " + std::to_string(lane_width));
  for (size_t i = 0; i < world_.lanes.size(); ++i) {
    const world::Lane& w = world_.lanes[i];
    if (w.id != static_cast<int>(i))
      throw std::invalid_argument("RoadMap: lane at index " + std::to_string(i) + " has id " + std::to_string(w.id) +
                                  " (ids must equal their index)");
    for (int next : w.successors)
      if (next < 0 || next >= static_cast<int>(world_.lanes.size()))
        throw std::invalid_argument("RoadMap: lane " + std::to_string(w.id) + " has unknown successor " +
                                    std::to_string(next));
    if (w.signal >= static_cast<int>(world_.signals.size()))
      throw std::invalid_argument("RoadMap: lane " + std::to_string(w.id) + " has unknown signal " +
                                  std::to_string(w.signal));
    lanes_.push_back(
        {w.id, w.roadblock, w.is_connector, baseline_of(w), lane_width, w.speed_limit, w.successors, w.signal});
  }
  for (const world::Crosswalk& c : world_.crosswalks) {
    Polygon outline;
    for (const world::Vec2& p : c.ring) outline.push_back(from_world(p));
    if (outline.size() > 1) outline.pop_back();  // the world's rings are closed
    crosswalks_.push_back({std::move(outline)});
  }
  drivable_polygons_ = junction_polygons(lanes_);
  for (const Lane& lane : lanes_) {
    const double inf = std::numeric_limits<double>::infinity();
    Bounds b{{inf, inf}, {-inf, -inf}};
    for (const Vec2& p : lane.baseline.points()) {
      b.low = {std::min(b.low.x, p.x), std::min(b.low.y, p.y)};
      b.high = {std::max(b.high.x, p.x), std::max(b.high.y, p.y)};
    }
    const Vec2 margin{0.5 * lane.width, 0.5 * lane.width};
    bounds_.push_back({b.low - margin, b.high + margin});
  }
}

double RoadMap::Bounds::distance(Vec2 p) const {
  const double dx = std::max({low.x - p.x, 0.0, p.x - high.x});
  const double dy = std::max({low.y - p.y, 0.0, p.y - high.y});
  return std::sqrt(dx * dx + dy * dy);
}

const Lane& RoadMap::lane(int id) const {
  if (id < 0 || id >= static_cast<int>(lanes_.size()))
    throw std::out_of_range("RoadMap: no lane with id " + std::to_string(id));
  return lanes_[static_cast<size_t>(id)];
}

double RoadMap::distance_to_lane(Vec2 p, const Lane& lane) const {
  const Polyline::Projection proj = lane.baseline.project(p);
  const bool beyond_ends = proj.s <= 0.0 || proj.s >= lane.baseline.length();
  if (!beyond_ends) return std::max(0.0, std::abs(proj.lateral) - 0.5 * lane.width);
  // Past an end the strip is cut square: distance to the end edge segment.
  const Pose end = lane.baseline.pose_at(proj.s);
  const Vec2 left{-std::sin(end.heading), std::cos(end.heading)};
  const Vec2 c = end.position();
  return point_segment_distance(p, c + (0.5 * lane.width) * left, c - (0.5 * lane.width) * left);
}

double RoadMap::distance_to_drivable_area(Vec2 p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon& polygon : drivable_polygons_) {
    if (point_in_polygon(p, polygon)) return 0.0;
    for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
      best = std::min(best, point_segment_distance(p, polygon[j], polygon[i]));
  }
  for (size_t i = 0; i < lanes_.size() && best > 0.0; ++i)
    if (bounds_[i].distance(p) < best) best = std::min(best, distance_to_lane(p, lanes_[i]));
  return best;
}

std::vector<int> RoadMap::lanes_containing(Vec2 p) const {
  std::vector<int> ids;
  for (size_t i = 0; i < lanes_.size(); ++i)
    if (bounds_[i].distance(p) == 0.0 && distance_to_lane(p, lanes_[i]) == 0.0) ids.push_back(lanes_[i].id);
  return ids;
}

std::optional<int> RoadMap::best_lane(Vec2 p, double heading) const {
  std::optional<int> best;
  double best_error = std::numeric_limits<double>::infinity();
  for (int id : lanes_containing(p)) {
    const Lane& l = lane(id);
    const double error = std::abs(wrap_angle(l.baseline.pose_at(l.baseline.project(p).s).heading - heading));
    if (error < best_error) {
      best_error = error;
      best = id;
    }
  }
  return best;
}

}  // namespace up::sim
