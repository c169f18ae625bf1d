#include "core/world/scenario_search.h"

#include "core/tensor/random.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

namespace up::world {
namespace {

constexpr int kT0 = kClosedLoopHistoryFrames;
constexpr int kEnd = kClosedLoopHistoryFrames + kClosedLoopSimulatedSteps;  // last simulated frame
constexpr uint64_t kMaxWorlds = 400;
constexpr double kLaneHalfWidth = 1.75;  // m, |lateral| of a vehicle in the ego's lane
constexpr double kAtRest = 0.3;          // m/s

double speed(const AgentState& s) { return std::hypot(s.vx, s.vy); }

// A candidate ego's log, with the questions the situations ask of it.
struct Drive {
  const WorldLog& log;
  const AgentTrack& ego;

  const AgentState& at(int f) const { return ego.states[static_cast<size_t>(f)]; }
  double speed_at(int f) const { return speed(at(f)); }
  const Lane& lane_at(int f) const { return log.map.lanes[static_cast<size_t>(ego.lanes[static_cast<size_t>(f)])]; }
  // (forward, left) of a world point in the ego's frame at f.
  std::pair<double, double> local(int f, double x, double y) const {
    const AgentState& e = at(f);
    const double c = std::cos(e.heading), s = std::sin(e.heading), dx = x - e.x, dy = y - e.y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  // The bumper gap to the nearest vehicle ahead in the ego's lane at f, if its length >= min_length.
  double lead_gap(int f, double min_length = 0.0) const {
    double best = 1e9, best_length = 0;
    for (const AgentTrack& t : log.tracks) {
      if (&t == &ego || t.type != AgentType::kVehicle || !t.states[static_cast<size_t>(f)].valid) continue;
      const auto [forward, left] = local(f, t.states[static_cast<size_t>(f)].x, t.states[static_cast<size_t>(f)].y);
      if (forward <= 0 || std::abs(left) > kLaneHalfWidth) continue;
      const double gap = forward - 0.5 * (ego.length + t.length);
      if (gap < best) {
        best = gap;
        best_length = t.length;
      }
    }
    return best_length >= min_length ? best : 1e9;
  }
  int vehicles_within(int f, double radius) const {
    int n = 0;
    for (const AgentTrack& t : log.tracks) {
      if (&t == &ego || t.type != AgentType::kVehicle || !t.states[static_cast<size_t>(f)].valid) continue;
      const AgentState& s = t.states[static_cast<size_t>(f)];
      n += std::hypot(s.x - at(f).x, s.y - at(f).y) <= radius;
    }
    return n;
  }
  bool walking_pedestrian_ahead(int f, double reach) const {
    for (const AgentTrack& t : log.tracks) {
      if (t.type != AgentType::kPedestrian || !t.states[static_cast<size_t>(f)].valid ||
          speed(t.states[static_cast<size_t>(f)]) < kAtRest)
        continue;
      const auto [forward, left] = local(f, t.states[static_cast<size_t>(f)].x, t.states[static_cast<size_t>(f)].y);
      if (forward > 0 && forward <= reach && std::abs(left) <= 10.0) return true;
    }
    return false;
  }
  double mean_speed(int first, int last) const {
    double sum = 0;
    for (int f = first; f <= last; ++f) sum += speed_at(f);
    return sum / (last - first + 1);
  }
  // Enters a connector with `turn` (signalised if asked) during (t0, t0 + 5 s], from a road lane at t0.
  bool starts_crossing(Lane::Turn turn, bool signalised) const {
    if (lane_at(kT0).is_connector) return false;
    for (int f = kT0 + 1; f <= kT0 + 50; ++f) {
      const Lane& l = lane_at(f);
      if (l.is_connector) return l.turn == turn && (!signalised || l.signal >= 0);
    }
    return false;
  }
  bool changes_lane() const {
    for (int f = kT0 + 1; f <= kT0 + 100; ++f) {
      const Lane& before = lane_at(f - 1);
      const int now = ego.lanes[static_cast<size_t>(f)];
      if (now == before.left || now == before.right) return true;
    }
    return false;
  }
};

using Situation = std::function<bool(const Drive&)>;

const std::map<std::string, Situation>& situations() {
  static const std::map<std::string, Situation> table{
      {"starting_left_turn", [](const Drive& d) { return d.starts_crossing(Lane::Turn::kLeft, false); }},
      {"starting_right_turn", [](const Drive& d) { return d.starts_crossing(Lane::Turn::kRight, false); }},
      {"starting_straight_traffic_light_intersection_traversal",
       [](const Drive& d) { return d.starts_crossing(Lane::Turn::kStraight, true); }},
      // Moving at t0, at rest within 10 s with a vehicle at most 10 m ahead.
      {"stopping_with_lead",
       [](const Drive& d) {
         if (d.speed_at(kT0) < 3.0) return false;
         for (int f = kT0 + 1; f <= kT0 + 100; ++f)
           if (d.speed_at(f) < kAtRest) return d.lead_gap(f) <= 10.0;
         return false;
       }},
      // Above 3 m/s for 10 s in one lane chain, a vehicle at most 40 m ahead at 0, 5 and 10 s.
      {"following_lane_with_lead",
       [](const Drive& d) {
         for (int f = kT0; f <= kT0 + 100; ++f)
           if (d.speed_at(f) < 3.0) return false;
         return !d.changes_lane() && d.lead_gap(kT0) <= 40.0 && d.lead_gap(kT0 + 50) <= 40.0 &&
                d.lead_gap(kT0 + 100) <= 40.0;
       }},
      {"changing_lane", [](const Drive& d) { return d.changes_lane(); }},
      // On a turn connector with |v ω| >= 2 m/s² within the simulated 15 s.
      {"high_lateral_acceleration",
       [](const Drive& d) {
         for (int f = kT0; f <= kEnd; ++f)
           if (d.lane_at(f).is_connector && d.lane_at(f).turn != Lane::Turn::kStraight &&
               std::abs(d.speed_at(f) * d.at(f).yaw_rate) >= 2.0)
             return true;
         return false;
       }},
      // At least 12 m/s at t0 and on average over the simulated 15 s.
      {"high_magnitude_speed",
       [](const Drive& d) { return d.speed_at(kT0) >= 12.0 && d.mean_speed(kT0, kEnd) >= 12.0; }},
      // Moving but slowly: 0.3-3 m/s at t0 and on average over the next 5 s.
      {"low_magnitude_speed",
       [](const Drive& d) {
         const double mean = d.mean_speed(kT0, kT0 + 50);
         return d.speed_at(kT0) > kAtRest && d.speed_at(kT0) < 3.0 && mean > kAtRest && mean < 3.0;
       }},
      // Below 1 m/s within 10 s while a pedestrian walks at most 20 m ahead.
      {"waiting_for_pedestrian_to_cross",
       [](const Drive& d) {
         for (int f = kT0; f <= kT0 + 100; ++f)
           if (d.speed_at(f) < 1.0 && d.walking_pedestrian_ahead(f, 20.0)) return true;
         return false;
       }},
      {"behind_long_vehicle", [](const Drive& d) { return d.lead_gap(kT0, 8.0) <= 30.0; }},
      // At rest for the first 5 s with at least 3 vehicles within 20 m.
      {"stationary_in_traffic",
       [](const Drive& d) {
         for (int f = kT0; f <= kT0 + 50; ++f)
           if (d.speed_at(f) >= kAtRest) return false;
         return d.vehicles_within(kT0, 20.0) >= 3;
       }},
      // Moving with at least 5 vehicles within 25 m at t0.
      {"near_multiple_vehicles",
       [](const Drive& d) { return d.speed_at(kT0) > 3.0 && d.vehicles_within(kT0, 25.0) >= 5; }},
  };
  return table;
}

// Corners of a box centred at s with the given size.
std::array<Vec2, 4> corners(const AgentState& s, double length, double width) {
  const Vec2 f = 0.5 * length * Vec2(std::cos(s.heading), std::sin(s.heading));
  const Vec2 l = 0.5 * width * Vec2(-std::sin(s.heading), std::cos(s.heading));
  const Vec2 c(s.x, s.y);
  return {c + f + l, c + f - l, c - f - l, c - f + l};
}

// Separating-axis test of two rectangles.
bool overlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  for (const auto* box : {&a, &b})
    for (int e = 0; e < 2; ++e) {
      const Vec2 d = (*box)[static_cast<size_t>(e) + 1] - (*box)[static_cast<size_t>(e)];
      const Vec2 axis(-d.y(), d.x());
      double a_low = 1e18, a_high = -1e18, b_low = 1e18, b_high = -1e18;
      for (const Vec2& p : a) a_low = std::min(a_low, axis.dot(p)), a_high = std::max(a_high, axis.dot(p));
      for (const Vec2& p : b) b_low = std::min(b_low, axis.dot(p)), b_high = std::max(b_high, axis.dot(p));
      if (a_high < b_low || b_high < a_low) return false;
    }
  return true;
}

bool logged_contact(const WorldLog& log, const AgentTrack& ego, const EgoFootprint& footprint) {
  for (int f = kT0; f <= kEnd; ++f) {
    const AgentState& e = ego.states[static_cast<size_t>(f)];
    const auto mine = corners(e, footprint.length, footprint.width);
    for (const AgentTrack& t : log.tracks) {
      const AgentState& s = t.states[static_cast<size_t>(f)];
      if (&t == &ego || !s.valid || std::hypot(s.x - e.x, s.y - e.y) > 0.5 * (footprint.length + t.length) + 3.0)
        continue;
      if (overlap(mine, corners(s, t.length, t.width))) return true;
    }
  }
  return false;
}

// lane_chain from t0, preceded by the lanes of the roadblocks the track drove through before t0.
std::vector<int> route_of(const RoadMap& map, const AgentTrack& ego) {
  std::vector<int> route = lane_chain(map, ego, kT0);
  std::vector<int> earlier;  // roadblocks before t0's, latest first
  for (int f = kT0 - 1; f >= 0; --f) {
    const int block = map.lanes[static_cast<size_t>(ego.lanes[static_cast<size_t>(f)])].roadblock;
    const int later = earlier.empty() ? map.lanes[static_cast<size_t>(route.front())].roadblock : earlier.back();
    if (block != later) earlier.push_back(block);
  }
  for (int block : earlier) {
    const auto& preds = map.lanes[static_cast<size_t>(route.front())].predecessors;
    const auto it = std::find_if(preds.begin(), preds.end(),
                                 [&](int p) { return map.lanes[static_cast<size_t>(p)].roadblock == block; });
    if (it == preds.end()) break;
    route.insert(route.begin(), *it);
  }
  return route;
}

}  // namespace

const std::vector<std::string>& closed_loop_scenario_types() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, situation] : situations()) n.push_back(name);
    return n;
  }();
  return names;
}

FoundScenario find_closed_loop_scenario(const std::string& type, uint64_t seed, const EgoFootprint& footprint) {
  const auto it = situations().find(type);
  if (it == situations().end()) throw std::invalid_argument("unknown scenario type '" + type + "'");
  Rng pick(seed, 0x5CE1A210ULL);
  for (uint64_t index = 0; index < kMaxWorlds; ++index) {
    FoundScenario found{generate_closed_loop_world(seed, index), {}};
    WorldLog& log = found.world.log;
    if (log.steps() != kClosedLoopFrames) throw std::logic_error("closed-loop world: wrong number of frames");
    std::vector<int> candidates;
    for (size_t i = 0; i < log.tracks.size(); ++i)
      if (can_be_ego(log, log.tracks[i]) && it->second(Drive{log, log.tracks[i]}) &&
          !logged_contact(log, log.tracks[i], footprint))
        candidates.push_back(static_cast<int>(i));
    if (candidates.empty()) continue;
    log.ego = candidates[pick.below(candidates.size())];
    found.route_lanes = route_of(log.map, log.tracks[static_cast<size_t>(log.ego)]);
    return found;
  }
  throw std::runtime_error("scenario type " + type + ", seed " + std::to_string(seed) + ": no world among the first " +
                           std::to_string(kMaxWorlds) + " has that situation");
}

}  // namespace up::world
