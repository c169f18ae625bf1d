#include "core/simulation/intersection_map.h"

#include <cmath>
#include <stdexcept>

namespace up::sim {
namespace {

Vec2 unit(Heading h) {
  switch (h) {
    case Heading::east: return {1.0, 0.0};
    case Heading::north: return {0.0, 1.0};
    case Heading::west: return {-1.0, 0.0};
    case Heading::south: return {0.0, -1.0};
  }
  return {1.0, 0.0};
}
Vec2 right_of(Vec2 u) { return {u.y, -u.x}; }

// A straight baseline needs only its two ends (projection cost grows with the point count).
std::vector<Vec2> straight(Vec2 a, Vec2 b) { return {a, b}; }

// Quadratic Bezier from a (heading u) to b (heading v), control point where the two lines meet.
std::vector<Vec2> turn_curve(Vec2 a, Vec2 u, Vec2 b, Vec2 v) {
  const double denom = cross(u, v);
  const double t = cross(b - a, v) / denom;  // a + t u = b - w v
  const Vec2 control = a + t * u;
  std::vector<Vec2> points;
  for (int k = 0; k <= 20; ++k) {
    const double s = k / 20.0;
    points.push_back(((1 - s) * (1 - s)) * a + (2 * s * (1 - s)) * control + (s * s) * b);
  }
  return points;
}

}  // namespace

Heading IntersectionMap::exit_heading(Heading travel, Turn turn) const {
  const int h = static_cast<int>(travel);
  if (turn == Turn::left) return static_cast<Heading>((h + 1) % 4);
  if (turn == Turn::right) return static_cast<Heading>((h + 3) % 4);
  return travel;
}

IntersectionMap::IntersectionMap(const IntersectionSpec& spec) : spec_(spec) {
  std::vector<Lane> lanes;
  const double h = spec.junction_half_size, length = spec.arm_length;
  const auto offset = [&](int i) { return (0.5 + i) * spec.lane_width; };
  const auto add = [&](std::vector<Vec2> points, int roadblock, bool is_connector, int light) {
    Lane lane;
    lane.id = static_cast<int>(lanes.size());
    lane.roadblock = roadblock;
    lane.is_connector = is_connector;
    lane.baseline = Polyline(std::move(points));
    lane.width = spec.lane_width;
    lane.speed_limit = spec.speed_limit;
    lane.traffic_light = light;
    lanes.push_back(std::move(lane));
    return lanes.back().id;
  };
  for (int d = 0; d < 4; ++d) {
    const Vec2 u = unit(static_cast<Heading>(d)), r = right_of(u);
    for (int i = 0; i < 2; ++i) {
      incoming_[d][i] = add(straight((-(h + length)) * u + offset(i) * r, (-h) * u + offset(i) * r), 2 * d, false, -1);
      outgoing_[d][i] = add(straight(h * u + offset(i) * r, (h + length) * u + offset(i) * r), 2 * d + 1, false, -1);
    }
  }
  for (int d = 0; d < 4; ++d) {
    const Vec2 u = unit(static_cast<Heading>(d)), r = right_of(u);
    const int light = d % 2;  // east/west -> 0, north/south -> 1
    for (int i = 0; i < 2; ++i) {
      for (int t = 0; t < 3; ++t) connector_[d][i][t] = -1;
      const Vec2 entry = (-h) * u + offset(i) * r;
      connector_[d][i][0] = add(straight(entry, h * u + offset(i) * r), 8 + d, true, light);
      const Turn turn = i == 0 ? Turn::left : Turn::right;
      const Heading exit = exit_heading(static_cast<Heading>(d), turn);
      const Vec2 v = unit(exit), rv = right_of(v);
      connector_[d][i][static_cast<int>(turn)] =
          add(turn_curve(entry, u, h * v + offset(i) * rv, v), 8 + d, true, light);
    }
  }
  for (int d = 0; d < 4; ++d)
    for (int i = 0; i < 2; ++i)
      for (int t = 0; t < 3; ++t) {
        const int c = connector_[d][i][t];
        if (c < 0) continue;
        lanes[static_cast<size_t>(incoming_[d][i])].successors.push_back(c);
        const Heading exit = exit_heading(static_cast<Heading>(d), static_cast<Turn>(t));
        lanes[static_cast<size_t>(c)].successors.push_back(outgoing_[static_cast<int>(exit)][i]);
      }
  std::vector<Crosswalk> crosswalks;
  for (int d = 0; d < 4; ++d) {
    const Vec2 u = unit(static_cast<Heading>(d)), r = right_of(u);
    const double across = 2.0 * spec.lane_width + 0.5;
    const Vec2 near = (-(h + 1.0)) * u, far = (-(h + 4.0)) * u;
    crosswalks.push_back({{near + across * r, far + across * r, far - across * r, near - across * r}});
  }
  const Polygon junction{{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  map_ = RoadMap(std::move(lanes), std::move(crosswalks), {junction});
}

int IntersectionMap::incoming(Heading travel, int lane_index) const { return incoming_[static_cast<int>(travel)][lane_index]; }
int IntersectionMap::outgoing(Heading travel, int lane_index) const { return outgoing_[static_cast<int>(travel)][lane_index]; }

int IntersectionMap::connector(Heading travel, int lane_index, Turn turn) const {
  const int id = connector_[static_cast<int>(travel)][lane_index][static_cast<int>(turn)];
  if (id < 0)
    throw std::invalid_argument("IntersectionMap: lane " + std::to_string(lane_index) + " has no such turn");
  return id;
}

std::vector<int> IntersectionMap::route(Heading travel, int lane_index, Turn turn) const {
  return {incoming(travel, lane_index), connector(travel, lane_index, turn),
          outgoing(exit_heading(travel, turn), lane_index)};
}

Vec2 IntersectionMap::before_junction(Heading travel, int lane_index, double distance) const {
  const Vec2 u = unit(travel), r = right_of(u);
  return (-(spec_.junction_half_size + distance)) * u + ((0.5 + lane_index) * spec_.lane_width) * r;
}

}  // namespace up::sim
