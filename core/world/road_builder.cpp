#include "core/world/road_builder.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>

namespace up::world {
namespace {

constexpr double kSampleSpacing = 1.0;   // m between centreline vertices
constexpr double kCrosswalkWidth = 4.0;  // m along the road
constexpr double kAllRedSeconds = 1.0;

// The reference line of one road: starts at `origin` with `heading`, constant curvature.
struct RoadReference {
  Vec2 origin;
  double heading = 0;
  double curvature = 0;

  Vec2 point(double u) const {
    if (std::abs(curvature) < 1e-9) return origin + u * Vec2(std::cos(heading), std::sin(heading));
    const double r = 1.0 / curvature;
    const double h = heading + curvature * u;
    return origin + r * Vec2(std::sin(h) - std::sin(heading), std::cos(heading) - std::cos(h));
  }
  double heading_at(double u) const { return heading + curvature * u; }
  Vec2 offset_point(double u, double left) const {
    const double h = heading_at(u);
    return point(u) + left * Vec2(-std::sin(h), std::cos(h));
  }
};

Polyline sample_offset(const RoadReference& ref, double u0, double u1, double left) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(u1 - u0) / kSampleSpacing)) + 1);
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) pts.push_back(ref.offset_point(u0 + (u1 - u0) * i / (n - 1), left));
  return Polyline(std::move(pts));
}

std::vector<double> segment_cuts(double length, Rng& rng) {
  std::vector<double> cuts{0.0};
  while (length - cuts.back() > 70.0) cuts.push_back(cuts.back() + rng.uniform(40.0f, 70.0f));
  cuts.push_back(length);
  return cuts;
}

class MapBuilder {
 public:
  MapBuilder(const RoadLayoutConfig& c, Rng& rng) : c_(c), rng_(rng) {}

  // One direction of one road as consecutive segments; returns per lane index the lane ids from
  // the first to the last segment in the direction of travel.
  std::vector<std::vector<int>> add_direction(const RoadReference& ref, double length, bool forward) {
    const std::vector<double> cuts = segment_cuts(length, rng_);
    const int n = c_.lanes_per_direction;
    std::vector<std::vector<int>> chains(static_cast<size_t>(n));
    const size_t segments = cuts.size() - 1;
    for (size_t k = 0; k < segments; ++k) {
      const size_t seg = forward ? k : segments - 1 - k;
      const double u0 = forward ? cuts[seg] : cuts[seg + 1];
      const double u1 = forward ? cuts[seg + 1] : cuts[seg];
      const int block = next_roadblock_++;
      for (int i = 0; i < n; ++i) {
        // Lane i = 0 is next to the road's centre line; forward lanes are right of the reference.
        const double offset = (i + 0.5) * c_.lane_width * (forward ? -1.0 : 1.0);
        const int id = add_lane(sample_offset(ref, u0, u1, offset), c_.speed_limit, block);
        if (!chains[static_cast<size_t>(i)].empty()) link(chains[static_cast<size_t>(i)].back(), id);
        chains[static_cast<size_t>(i)].push_back(id);
      }
      for (int i = 0; i + 1 < n; ++i) {  // i is left of i + 1 in the direction of travel
        Lane& inner = map_.lanes[static_cast<size_t>(chains[static_cast<size_t>(i)].back())];
        Lane& outer = map_.lanes[static_cast<size_t>(chains[static_cast<size_t>(i + 1)].back())];
        inner.right = outer.id;
        outer.left = inner.id;
      }
    }
    return chains;
  }

  int add_lane(Polyline line, double speed_limit, int roadblock) {
    Lane lane;
    lane.id = static_cast<int>(map_.lanes.size());
    lane.centerline = std::move(line);
    lane.speed_limit = speed_limit;
    lane.roadblock = roadblock;
    map_.lanes.push_back(std::move(lane));
    return map_.lanes.back().id;
  }

  void link(int from, int to) {
    map_.lanes[static_cast<size_t>(from)].successors.push_back(to);
    map_.lanes[static_cast<size_t>(to)].predecessors.push_back(from);
  }

  // A cubic Bézier connector from the end of lane `from` to the start of lane `to`.
  void add_connector(int from, int to, Lane::Turn turn, int signal, int roadblock) {
    const Polyline& a = map_.lanes[static_cast<size_t>(from)].centerline;
    const Polyline& b = map_.lanes[static_cast<size_t>(to)].centerline;
    const Vec2 p0 = a.points().back(), p3 = b.points().front();
    const double h0 = a.heading_at(a.length()), h3 = b.heading_at(0.0);
    const double reach = 0.4 * (p3 - p0).norm();
    const Vec2 p1 = p0 + reach * Vec2(std::cos(h0), std::sin(h0));
    const Vec2 p2 = p3 - reach * Vec2(std::cos(h3), std::sin(h3));
    const int n = std::max(3, static_cast<int>(std::ceil(1.3 * (p3 - p0).norm() / kSampleSpacing)));
    std::vector<Vec2> pts;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n, m = 1 - t;
      pts.push_back(m * m * m * p0 + 3 * m * m * t * p1 + 3 * m * t * t * p2 + t * t * t * p3);
    }
    const double limit = c_.speed_limit * (turn == Lane::Turn::kStraight ? 1.0
                                           : turn == Lane::Turn::kLeft   ? c_.left_turn_speed
                                                                         : c_.right_turn_speed);
    const int id = add_lane(Polyline(std::move(pts)), limit, roadblock);
    Lane& lane = map_.lanes[static_cast<size_t>(id)];
    lane.is_connector = true;
    lane.turn = turn;
    lane.signal = signal;
    link(from, id);
    link(id, to);
  }

  void add_crosswalk(const RoadReference& ref, double u, double half_width, int signal) {
    Crosswalk cw;
    cw.signal = signal;
    const double u0 = u - kCrosswalkWidth / 2, u1 = u + kCrosswalkWidth / 2;
    cw.ring = {ref.offset_point(u0, -half_width), ref.offset_point(u1, -half_width), ref.offset_point(u1, half_width),
               ref.offset_point(u0, half_width), ref.offset_point(u0, -half_width)};
    cw.walk_path = Polyline({ref.offset_point(u, -half_width - 1.0), ref.offset_point(u, half_width + 1.0)});
    map_.crosswalks.push_back(std::move(cw));
  }

  int new_roadblock() { return next_roadblock_++; }
  RoadMap& map() { return map_; }

 private:
  const RoadLayoutConfig& c_;
  Rng& rng_;
  RoadMap map_;
  int next_roadblock_ = 0;
};

void build_straight_road(const RoadLayoutConfig& c, Rng& rng, MapBuilder& b) {
  const double length = 2 * c.arm_length;
  const RoadReference ref{Vec2(-c.arm_length, 0), 0.0, rng.uniform(-1.0f, 1.0f) * c.max_curvature};
  b.add_direction(ref, length, true);
  b.add_direction(ref, length, false);
  if (c.mid_block_crosswalk) b.add_crosswalk(ref, c.arm_length, c.lanes_per_direction * c.lane_width + 1.0, -1);
}

// Which junction arms share a signal phase: each arm is paired with its most opposite arm.
std::vector<int> phase_groups(const std::vector<double>& angles) {
  std::vector<int> group(angles.size(), -1);
  int next = 0;
  for (size_t a = 0; a < angles.size(); ++a) {
    if (group[a] >= 0) continue;
    group[a] = next;
    for (size_t b = a + 1; b < angles.size(); ++b)
      if (group[b] < 0 && std::abs(std::abs(wrap_angle(angles[b] - angles[a])) - M_PI) < 0.5) group[b] = next;
    ++next;
  }
  return group;
}

void build_junction(const RoadLayoutConfig& c, Rng& rng, MapBuilder& b) {
  const int arms = c.layout == Layout::kFourWay ? 4 : 3;
  const double rotation = rng.uniform(-static_cast<float>(M_PI), static_cast<float>(M_PI));
  std::vector<double> angles;
  for (int a = 0; a < arms; ++a) {  // a T junction: the through road plus one side arm
    const double base = arms == 4 ? a * M_PI / 2 : (a == 0 ? 0.0 : a == 1 ? M_PI : M_PI / 2);
    angles.push_back(wrap_angle(rotation + base + rng.uniform(-0.15f, 0.15f)));
  }
  const std::vector<int> group = phase_groups(angles);
  const int groups = *std::max_element(group.begin(), group.end()) + 1;
  const double green = rng.uniform(12.0f, 25.0f), yellow = 3.0, cycle = groups * (green + yellow + kAllRedSeconds);
  const double phase0 = rng.uniform(0.0f, static_cast<float>(cycle));
  std::vector<int> signal_of_group;
  for (int g = 0; g < groups && c.signalized; ++g) {
    b.map().signals.push_back({green, yellow, cycle - green - yellow, phase0 - g * (green + yellow + kAllRedSeconds)});
    signal_of_group.push_back(g);
  }

  std::vector<std::vector<std::vector<int>>> incoming(static_cast<size_t>(arms)), outgoing(static_cast<size_t>(arms));
  for (int a = 0; a < arms; ++a) {
    const double h = angles[static_cast<size_t>(a)];
    const RoadReference ref{c.junction_radius * Vec2(std::cos(h), std::sin(h)), h,
                            rng.uniform(-1.0f, 1.0f) * c.max_curvature};
    outgoing[static_cast<size_t>(a)] = b.add_direction(ref, c.arm_length, true);
    incoming[static_cast<size_t>(a)] = b.add_direction(ref, c.arm_length, false);
    b.add_crosswalk(ref, 5.0, c.lanes_per_direction * c.lane_width + 1.0,
                    c.signalized ? signal_of_group[static_cast<size_t>(group[static_cast<size_t>(a)])] : -1);
  }
  const int n = c.lanes_per_direction;
  for (int a = 0; a < arms; ++a) {
    const double travel = angles[static_cast<size_t>(a)] + M_PI;  // heading when entering the junction
    const int signal = c.signalized ? signal_of_group[static_cast<size_t>(group[static_cast<size_t>(a)])] : -1;
    for (int t = 0; t < arms; ++t) {
      if (t == a) continue;
      const double rel = wrap_angle(angles[static_cast<size_t>(t)] - travel);
      const Lane::Turn turn = std::abs(rel) < M_PI / 4 ? Lane::Turn::kStraight
                              : rel > 0                ? Lane::Turn::kLeft
                                                       : Lane::Turn::kRight;
      const int block = b.new_roadblock();
      for (int i = 0; i < n; ++i) {
        const bool allowed = turn == Lane::Turn::kStraight || (turn == Lane::Turn::kLeft && i == 0) ||
                             (turn == Lane::Turn::kRight && i == n - 1);
        if (!allowed) continue;
        const int target = turn == Lane::Turn::kStraight ? i : turn == Lane::Turn::kLeft ? 0 : n - 1;
        b.add_connector(incoming[static_cast<size_t>(a)][static_cast<size_t>(i)].back(),
                        outgoing[static_cast<size_t>(t)][static_cast<size_t>(target)].front(), turn, signal, block);
      }
    }
  }
}

}  // namespace

RoadMap build_road_map(const RoadLayoutConfig& config, Rng& rng) {
  MapBuilder builder(config, rng);
  if (config.layout == Layout::kStraightRoad) build_straight_road(config, rng, builder);
  else build_junction(config, rng, builder);
  return std::move(builder.map());
}

}  // namespace up::world
