#include "core/simulation/metrics/collision_metrics.h"

#include "core/geometry/angle.h"
#include "core/simulation/metrics/ego_area.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace up::sim {

const char* collision_type_name(CollisionType type) {
  switch (type) {
    case CollisionType::kStoppedEgo: return "stopped_ego";
    case CollisionType::kStoppedTrack: return "stopped_track";
    case CollisionType::kActiveFront: return "active_front";
    case CollisionType::kActiveRear: return "active_rear";
    case CollisionType::kActiveLateral: return "active_lateral";
  }
  return "unknown";
}

namespace {

// |angle| between `heading` and the direction from `from` to `to`.
double bearing(Vec2 from, double heading, Vec2 to) {
  const Vec2 d = to - from;
  return std::abs(wrap_angle(std::atan2(d.y, d.x) - heading));
}

CollisionType classify(const SimulationFrame& frame, const ObservedAgent& track, const OrientedBox& ego,
                       const CollisionConfig& config) {
  if (std::abs(frame.ego.velocity) <= config.stopped_speed) return CollisionType::kStoppedEgo;
  if (track.type == AgentType::kStaticObject || track.speed() <= config.stopped_speed)
    return CollisionType::kStoppedTrack;
  if (bearing(frame.ego.rear_axle.position(), frame.ego.rear_axle.heading, track.box.center.position()) >
      config.behind_angle)
    return CollisionType::kActiveRear;
  const auto corners = ego.corners();  // front-left, front-right, ...
  if (segment_intersects_box(corners[0], corners[1], track.box)) return CollisionType::kActiveFront;
  return CollisionType::kActiveLateral;
}

}  // namespace

std::vector<Collision> find_collisions(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle,
                                       const CollisionConfig& config) {
  std::vector<Collision> collisions;
  std::set<int> collided;
  for (size_t k = 0; k < log.frames.size(); ++k) {
    const SimulationFrame& frame = log.frames[k];
    const OrientedBox ego = ego_box(frame.ego.rear_axle, vehicle);
    for (const ObservedAgent& track : frame.agents) {
      if (collided.count(track.id) || !boxes_intersect(ego, track.box)) continue;
      collided.insert(track.id);
      Collision c{static_cast<int>(k), track.id, track.type, classify(frame, track, ego, config), false};
      if (c.type == CollisionType::kStoppedTrack || c.type == CollisionType::kActiveFront) c.at_fault = true;
      if (c.type == CollisionType::kActiveLateral) {
        const EgoArea area = classify_ego_area(ego, map);
        c.at_fault = area.in_multiple_lanes || area.non_drivable;
      }
      collisions.push_back(c);
    }
  }
  return collisions;
}

double at_fault_collision_score(const std::vector<Collision>& collisions) {
  int vehicles = 0, vulnerable = 0, objects = 0;
  for (const Collision& c : collisions) {
    if (!c.at_fault) continue;
    if (c.agent_type == AgentType::kVehicle) ++vehicles;
    else if (c.agent_type == AgentType::kStaticObject) ++objects;
    else ++vulnerable;
  }
  const auto term = [](int count, int threshold) { return std::max(0.0, 1.0 - count / (threshold + 1.0)); };
  return term(vehicles, 0) * term(vulnerable, 0) * term(objects, 1);
}

std::vector<double> time_to_collision(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle,
                                      const std::vector<Collision>& collisions, const TtcConfig& config) {
  const double infinity = std::numeric_limits<double>::infinity();
  std::map<int, int> first_contact;  // track -> frame
  std::set<int> at_fault_frames;
  for (const Collision& c : collisions) {
    first_contact[c.track] = c.frame;
    if (c.at_fault) at_fault_frames.insert(c.frame);
  }
  const int steps = static_cast<int>(std::lround(config.horizon / config.time_step));
  std::vector<double> ttc(log.frames.size(), infinity);
  for (size_t k = 0; k < log.frames.size(); ++k) {
    if (at_fault_frames.count(static_cast<int>(k))) {
      ttc[k] = 0.0;
      continue;
    }
    const SimulationFrame& frame = log.frames[k];
    const double speed = frame.ego.velocity;
    if (std::abs(speed) <= config.stopped_ego_speed) continue;
    const OrientedBox ego = ego_box(frame.ego.rear_axle, vehicle);
    const EgoArea area = classify_ego_area(ego, map);
    const bool wide_search = area.in_multiple_lanes || area.non_drivable || area.in_intersection;
    const Vec2 ego_step = (speed * config.time_step) * Vec2{std::cos(ego.center.heading), std::sin(ego.center.heading)};
    for (const ObservedAgent& track : frame.agents) {
      const auto contact = first_contact.find(track.id);
      if (contact != first_contact.end() && contact->second <= static_cast<int>(k)) continue;  // collided: removed
      const double angle = bearing(ego.center.position(), ego.center.heading, track.box.center.position());
      const bool relevant = angle < config.ahead_angle || (wide_search && angle <= CollisionConfig{}.behind_angle);
      if (!relevant) continue;
      const Vec2 track_step = config.time_step * track.velocity;
      for (int i = 1; i <= steps && i * config.time_step < ttc[k]; ++i) {
        OrientedBox e = ego, t = track.box;
        e.center.x += i * ego_step.x;
        e.center.y += i * ego_step.y;
        t.center.x += i * track_step.x;
        t.center.y += i * track_step.y;
        if (boxes_intersect(e, t)) {
          ttc[k] = i * config.time_step;
          break;
        }
      }
    }
  }
  return ttc;
}

double ttc_score(const std::vector<double>& ttc, const TtcConfig& config) {
  for (double t : ttc)
    if (!(t > config.least_min_ttc)) return 0.0;
  return 1.0;
}

}  // namespace up::sim
