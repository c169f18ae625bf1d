#include "core/world/feature_builder.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace up {
namespace {

using world::AgentState;
using world::AgentTrack;
using world::Vec2;

// The ego rear-axle frame at t0: world → local.
struct LocalFrame {
  LocalFrame(const Vec2& origin_, double heading_)
      : origin(origin_), heading(heading_), c(std::cos(heading_)), s(std::sin(heading_)) {}
  Vec2 origin;
  double heading = 0;
  double c = 1, s = 0;  // cos, sin of heading

  Vec2 point(const Vec2& p) const {
    const Vec2 d = p - origin;
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  }
  Vec2 vector(double x, double y) const { return {c * x + s * y, -s * x + c * y}; }
  double angle(double h) const { return wrap_angle(h - heading); }
};

Vec2 rear_axle(const AgentState& s, double offset) {
  return {s.x - offset * std::cos(s.heading), s.y - offset * std::sin(s.heading)};
}

// Linear interpolation over the vertex index to `count` points (torch interpolate, align_corners).
std::vector<Vec2> resample_by_index(const std::vector<Vec2>& pts, int count) {
  std::vector<Vec2> out(static_cast<size_t>(count));
  const double last = static_cast<double>(pts.size() - 1);
  for (int j = 0; j < count; ++j) {
    const double pos = count > 1 ? j * last / (count - 1) : 0.0;
    const size_t i = std::min(static_cast<size_t>(pos), pts.size() - 2);
    const double t = pos - static_cast<double>(i);
    out[static_cast<size_t>(j)] = (1 - t) * pts[i] + t * pts[i + 1];
  }
  return out;
}

// Writes one polyline into rows of (points, features): x, y, heading (+ extra columns left as is).
void write_polyline(const std::vector<Vec2>& world_pts, const LocalFrame& frame, int count, float* dst, int features) {
  std::vector<Vec2> local;
  for (const Vec2& p : world_pts) local.push_back(frame.point(p));
  const std::vector<Vec2> pts = resample_by_index(local, count);
  for (int j = 0; j < count; ++j) {
    const int k = j + 1 < count ? j : j - 1;  // last heading repeats the one before
    const Vec2 d = pts[static_cast<size_t>(k + 1)] - pts[static_cast<size_t>(k)];
    float* row = dst + j * features;
    row[0] = static_cast<float>(pts[static_cast<size_t>(j)].x());
    row[1] = static_cast<float>(pts[static_cast<size_t>(j)].y());
    row[2] = static_cast<float>(wrap_angle(std::atan2(d.y(), d.x())));
  }
}

constexpr double kExcluded = std::numeric_limits<double>::max();  // a distance that never qualifies
constexpr double kAnyDistance = kExcluded / 2;                    // a radius that admits every candidate

// Indices of the `limit` candidates closest to p (distance function given), among those within radius.
template <typename DistanceFn>
std::vector<int> closest(int candidates, int limit, double radius, DistanceFn distance) {
  std::vector<std::pair<double, int>> ranked;
  for (int i = 0; i < candidates; ++i) {
    const double d = distance(i);
    if (d <= radius) ranked.push_back({d, i});
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> out;
  for (size_t i = 0; i < ranked.size() && static_cast<int>(i) < limit; ++i) out.push_back(ranked[i].second);
  return out;
}

void build_ego(const SceneSource& src, const LocalFrame& frame, double offset, Scene& scene) {
  const AgentTrack& ego = src.tracks[static_cast<size_t>(src.ego)];
  const int n = static_cast<int>(ego.states.size());
  const AgentState* later = &ego.states[static_cast<size_t>(src.t0)];
  for (int r = kScenePastFrames - 1; r >= 0; --r) {  // a missing frame takes the nearest later state
    const int t = src.t0 - (kScenePastFrames - 1) + r;
    if (t >= 0 && ego.states[static_cast<size_t>(t)].valid) later = &ego.states[static_cast<size_t>(t)];
    const AgentState& s = *later;
    const Vec2 p = frame.point(rear_axle(s, offset));
    const double c = std::cos(s.heading), sn = std::sin(s.heading);  // per-frame body frame
    const float row[kEgoPastFeatures] = {static_cast<float>(p.x()),
                                         static_cast<float>(p.y()),
                                         static_cast<float>(frame.angle(s.heading)),
                                         static_cast<float>(c * s.vx + sn * s.vy),
                                         static_cast<float>(-sn * s.vx + c * s.vy),
                                         static_cast<float>(c * s.ax + sn * s.ay),
                                         static_cast<float>(-sn * s.ax + c * s.ay)};
    std::copy(row, row + kEgoPastFeatures, scene.ego_agent_past.data() + r * kEgoPastFeatures);
  }
  for (int k = 0; k < kSceneFutureSteps; ++k) {
    const int t = src.t0 + 1 + k;
    if (t >= n || !ego.states[static_cast<size_t>(t)].valid) continue;
    const AgentState& s = ego.states[static_cast<size_t>(t)];
    const Vec2 p = frame.point(rear_axle(s, offset));
    float* row = scene.ego_agent_future.data() + k * kPoseFeatures;
    row[0] = static_cast<float>(p.x());
    row[1] = static_cast<float>(p.y());
    row[2] = static_cast<float>(frame.angle(s.heading));
  }
}

void write_agent_state(const AgentState& s, const AgentTrack& track, const LocalFrame& frame, float* row) {
  const Vec2 p = frame.point({s.x, s.y});
  const Vec2 v = frame.vector(s.vx, s.vy);
  row[neighbor_col::kX] = static_cast<float>(p.x());
  row[neighbor_col::kY] = static_cast<float>(p.y());
  row[neighbor_col::kHeading] = static_cast<float>(frame.angle(s.heading));
  row[neighbor_col::kVx] = static_cast<float>(v.x());
  row[neighbor_col::kVy] = static_cast<float>(v.y());
  row[neighbor_col::kYawRate] = static_cast<float>(s.yaw_rate);
  row[neighbor_col::kLength] = static_cast<float>(track.length);
  row[neighbor_col::kWidth] = static_cast<float>(track.width);
  row[neighbor_col::kIsVehicle] = track.type == world::AgentType::kVehicle ? 1.0f : 0.0f;
  row[neighbor_col::kIsPedestrian] = track.type == world::AgentType::kPedestrian ? 1.0f : 0.0f;
  row[neighbor_col::kIsBicycle] = track.type == world::AgentType::kBicycle ? 1.0f : 0.0f;
}

void build_neighbors(const SceneSource& src, const LocalFrame& frame, Scene& scene) {
  const int count = static_cast<int>(src.tracks.size());
  const auto t0 = static_cast<size_t>(src.t0);
  const std::vector<int> chosen = closest(count, kSceneNeighbors, kAnyDistance, [&](int i) {
    const AgentTrack& a = src.tracks[static_cast<size_t>(i)];
    if (i == src.ego || a.states.size() <= t0 || !a.states[t0].valid) return kExcluded;
    return (frame.point({a.states[t0].x, a.states[t0].y})).norm();
  });
  for (size_t slot = 0; slot < chosen.size(); ++slot) {
    const AgentTrack& a = src.tracks[static_cast<size_t>(chosen[slot])];
    // Past, newest to oldest, so a missing frame takes the nearest later available state.
    const AgentState* later = &a.states[t0];
    for (int r = kScenePastFrames - 1; r >= 0; --r) {
      const int t = src.t0 - (kScenePastFrames - 1) + r;
      if (t >= 0 && a.states[static_cast<size_t>(t)].valid) later = &a.states[static_cast<size_t>(t)];
      write_agent_state(*later, a, frame,
                        scene.neighbor_agents_past.data() + (slot * kScenePastFrames + r) * kNeighborFeatures);
    }
    for (int k = 0; k < kSceneFutureSteps; ++k) {
      const size_t t = t0 + 1 + static_cast<size_t>(k);
      if (t >= a.states.size() || !a.states[t].valid) continue;
      const Vec2 p = frame.point({a.states[t].x, a.states[t].y});
      float* row = scene.neighbor_agents_future.data() + (slot * kSceneFutureSteps + k) * kPoseFeatures;
      row[0] = static_cast<float>(p.x());
      row[1] = static_cast<float>(p.y());
      row[2] = static_cast<float>(frame.angle(a.states[t].heading));
    }
  }
}

void build_map(const SceneSource& src, const LocalFrame& frame, const FeatureBuilderConfig& config, Scene& scene) {
  const world::RoadMap& map = *src.map;
  const auto lane_distance = [&](int i) {
    return map.lanes[static_cast<size_t>(i)].centerline.distance_to(frame.origin);
  };
  const std::vector<int> lanes =
      closest(static_cast<int>(map.lanes.size()), kSceneLanes, config.map_radius, lane_distance);
  for (size_t k = 0; k < lanes.size(); ++k) {
    float* dst = scene.lanes.data() + k * kLanePoints * kLaneFeatures;
    write_polyline(map.lanes[static_cast<size_t>(lanes[k])].centerline.points(), frame, kLanePoints, dst,
                   kLaneFeatures);
    const int light = static_cast<int>(map.light_of_lane(lanes[k], src.time_s));  // green, yellow, red, unknown
    for (int j = 0; j < kLanePoints; ++j) dst[j * kLaneFeatures + lane_col::kGreen + light] = 1.0f;
  }
  const std::vector<int> crosswalks = closest(
      static_cast<int>(map.crosswalks.size()), kSceneCrosswalks, config.map_radius,
      [&](int i) { return world::Polyline(map.crosswalks[static_cast<size_t>(i)].ring).distance_to(frame.origin); });
  for (size_t k = 0; k < crosswalks.size(); ++k)
    write_polyline(map.crosswalks[static_cast<size_t>(crosswalks[k])].ring, frame, kCrosswalkPoints,
                   scene.crosswalks.data() + k * kCrosswalkPoints * kPoseFeatures, kPoseFeatures);
  const auto on_route = [&](int i) {
    const int block = map.lanes[static_cast<size_t>(i)].roadblock;
    return std::find(src.route_roadblocks.begin(), src.route_roadblocks.end(), block) != src.route_roadblocks.end();
  };
  const std::vector<int> route = closest(static_cast<int>(map.lanes.size()), kSceneRouteLanes, config.map_radius,
                                         [&](int i) { return on_route(i) ? lane_distance(i) : kExcluded; });
  for (size_t k = 0; k < route.size(); ++k)
    write_polyline(map.lanes[static_cast<size_t>(route[k])].centerline.points(), frame, kRoutePoints,
                   scene.route_lanes.data() + k * kRoutePoints * kPoseFeatures, kPoseFeatures);
}

}  // namespace

Scene build_scene(const SceneSource& src, const FeatureBuilderConfig& config) {
  if (src.map == nullptr) throw std::invalid_argument("build_scene: no map");
  if (src.ego < 0 || src.ego >= static_cast<int>(src.tracks.size()))
    throw std::invalid_argument("build_scene: ego index " + std::to_string(src.ego) + " out of range");
  const AgentTrack& ego = src.tracks[static_cast<size_t>(src.ego)];
  if (src.t0 < 0 || src.t0 >= static_cast<int>(ego.states.size()) || !ego.states[static_cast<size_t>(src.t0)].valid)
    throw std::invalid_argument("build_scene: ego not valid at t0 = " + std::to_string(src.t0));
  const AgentState& now = ego.states[static_cast<size_t>(src.t0)];
  const LocalFrame frame{rear_axle(now, config.rear_axle_to_center), now.heading};
  Scene scene = Scene::zeros();
  build_ego(src, frame, config.rear_axle_to_center, scene);
  build_neighbors(src, frame, scene);
  build_map(src, frame, config, scene);
  return scene;
}

}  // namespace up
