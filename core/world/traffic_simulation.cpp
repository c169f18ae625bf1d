#include "core/world/traffic_simulation.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace up::world {

double idm_acceleration(const IdmParams& p, double speed, double desired_speed, double gap, double closing_speed) {
  const double ratio = speed / std::max(desired_speed, 0.1);
  const double free = 1.0 - ratio * ratio * ratio * ratio;
  const double desired_gap =
      p.min_gap +
      std::max(0.0, speed * p.time_headway + speed * closing_speed / (2 * std::sqrt(p.max_accel * p.comfort_decel)));
  const double pressure = desired_gap / std::max(gap, 0.1);
  const double interaction = gap < std::numeric_limits<double>::max() / 2 ? pressure * pressure : 0.0;
  return p.max_accel * (free - interaction);
}

namespace {

constexpr double kLookahead = 80.0;         // m, how far along its path a driver looks
constexpr double kLaneChangeSeconds = 3.5;  // lateral move duration
constexpr double kStopLineSetback = 1.5;    // m before a lane's end
constexpr double kMaxDecel = 6.0;           // m/s², physical braking limit
constexpr double kAtRestSpeed = 0.3;        // m/s, below it a vehicle counts as stopped
constexpr double kMovingAgainSpeed = 1.0;   // m/s, above it a stopped vehicle counts as moving
constexpr double kAtLineDistance = 4.0;     // m, a vehicle this close to its stop line is at it
constexpr double kGiveWayRange = 30.0;      // m before the line where right of way is checked
constexpr double kGiveWayGapSeconds = 4.0;  // oncoming traffic closer than this keeps its priority
constexpr double kConflictClearance = 5.0;  // m past a conflict point after which it is free

// What holds a vehicle back (for TrafficEvents).
enum class Obstacle { kNone, kVehicle, kRedLight, kStopSign, kGiveWay, kCrosswalk };

struct Vehicle {
  int track = 0;
  bool bicycle = false;
  bool active = true;
  int lane = 0, next_lane = -1;
  double s = 0, speed = 0, lateral = 0, lateral_rate = 0;
  double speed_factor = 1.0;  // desired speed = lane limit × factor (vehicles)
  double desired_speed = 10;  // bicycles: fixed cruising speed
  IdmParams idm;
  bool stopped_at_line = false;  // came to rest at the all-way-stop line of its current lane
  double line_stop_time = 0;     // when (s): the arrival order at an all-way stop
  bool at_rest = false;
  Obstacle held_by = Obstacle::kNone;  // what limited it last step
};

// The nearest obstacle ahead along a vehicle's path.
struct Ahead {
  double gap = std::numeric_limits<double>::max();
  double speed = 0;
  Obstacle kind = Obstacle::kNone;
  double stop_sign_line = std::numeric_limits<double>::max();  // m to the all-way-stop line of the current lane
};

// Two connectors whose paths cross (or merge into one lane): where, on each.
struct Conflict {
  int other = 0;       // the other connector
  double own_s = 0;    // arc length of the conflict point on this connector
  double other_s = 0;  // ... and on the other
};

struct Pedestrian {
  int track = 0, crosswalk = 0;
  double progress = 0;  // m along the walk path
  int direction = 1;    // +1 forward along the path, -1 back
  double speed = 1.3, wait_s = 0;
  bool walking = false;
};

struct Parked {
  int track = 0;
  AgentState state;
};

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Every third vertex (and the last) with its arc length: enough to find where smooth connectors cross.
std::vector<std::pair<Vec2, double>> coarse_vertices(const Polyline& line) {
  const auto& pts = line.points();
  std::vector<std::pair<Vec2, double>> out;
  double s = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) s += (pts[i] - pts[i - 1]).norm();
    if (i % 3 == 0 || i + 1 == pts.size()) out.push_back({pts[i], s});
  }
  return out;
}

// The first crossing of two polylines (given coarsely), as arc lengths on each; false if none.
bool first_crossing(const std::vector<std::pair<Vec2, double>>& a, const std::vector<std::pair<Vec2, double>>& b,
                    double& sa, double& sb) {
  for (size_t i = 0; i + 1 < a.size(); ++i)
    for (size_t j = 0; j + 1 < b.size(); ++j) {
      const Vec2 da = a[i + 1].first - a[i].first, db = b[j + 1].first - b[j].first, d0 = b[j].first - a[i].first;
      const double denom = cross(da, db);
      if (std::abs(denom) < 1e-12) continue;
      const double t = cross(d0, db) / denom, u = cross(d0, da) / denom;
      if (t < 0 || t > 1 || u < 0 || u > 1) continue;
      sa = a[i].second + t * (a[i + 1].second - a[i].second);
      sb = b[j].second + u * (b[j + 1].second - b[j].second);
      return true;
    }
  return false;
}

// conflicts[lane]: the connectors crossing or merging with connector `lane` (empty for roads).
// Connectors leaving the same lane only diverge and never conflict.
std::vector<std::vector<Conflict>> connector_conflicts(const RoadMap& map) {
  std::vector<std::vector<Conflict>> out(map.lanes.size());
  std::vector<int> connectors;
  std::vector<std::vector<std::pair<Vec2, double>>> coarse(map.lanes.size());
  for (const Lane& lane : map.lanes)
    if (lane.is_connector) {
      connectors.push_back(lane.id);
      coarse[static_cast<size_t>(lane.id)] = coarse_vertices(lane.centerline);
    }
  for (size_t i = 0; i < connectors.size(); ++i)
    for (size_t j = i + 1; j < connectors.size(); ++j) {
      const Lane& a = map.lanes[static_cast<size_t>(connectors[i])];
      const Lane& b = map.lanes[static_cast<size_t>(connectors[j])];
      if (a.predecessors == b.predecessors) continue;
      double sa = 0, sb = 0;
      if (a.successors == b.successors) {
        sa = a.centerline.length();
        sb = b.centerline.length();
      } else if (!first_crossing(coarse[static_cast<size_t>(a.id)], coarse[static_cast<size_t>(b.id)], sa, sb)) {
        continue;
      }
      out[static_cast<size_t>(a.id)].push_back({b.id, sa, sb});
      out[static_cast<size_t>(b.id)].push_back({a.id, sb, sa});
    }
  return out;
}

// Where each lane crosses each crosswalk: (crosswalk, arc length on the lane).
std::vector<std::vector<std::pair<int, double>>> crosswalk_crossings(const RoadMap& map) {
  std::vector<std::vector<std::pair<int, double>>> out(map.lanes.size());
  for (size_t c = 0; c < map.crosswalks.size(); ++c) {
    const Polyline& path = map.crosswalks[c].walk_path;
    const Vec2 mid = path.point_at(path.length() / 2);
    for (const Lane& lane : map.lanes) {
      double s = 0, lateral = 0;
      lane.centerline.project(mid, s, lateral);
      const Vec2 q = lane.centerline.point_at(s);
      double ps = 0, pl = 0;
      path.project(q, ps, pl);
      if (std::abs(pl) < 2.5 && s > 0.5 && s < lane.centerline.length() - 0.5)
        out[static_cast<size_t>(lane.id)].push_back({static_cast<int>(c), s});
    }
  }
  return out;
}

class Simulation {
 public:
  Simulation(RoadMap map, const TrafficConfig& c, Rng& rng)
      : log_(WorldLog{std::move(map), {}, -1, c.dt * c.record_every, c.warmup_steps * c.dt}),
        map_(log_.map),
        c_(c),
        rng_(rng),
        crossings_(crosswalk_crossings(map_)),
        conflicts_(connector_conflicts(map_)) {
    compute_entry_lanes();
    place_initial_vehicles();
    place_pedestrians();
    place_parked();
  }

  WorldLog run() {
    for (int step = 0; step < c_.warmup_steps + c_.steps; ++step) {
      step_once(step * c_.dt);
      if (step >= c_.warmup_steps && (step - c_.warmup_steps) % c_.record_every == 0) record();
    }
    for (AgentTrack& t : log_.tracks) derive_motion(t, log_.dt);
    std::erase_if(log_.tracks, [](const AgentTrack& t) {
      return std::none_of(t.states.begin(), t.states.end(), [](const AgentState& s) { return s.valid; });
    });
    return std::move(log_);
  }

  const TrafficEvents& events() const { return events_; }

 private:
  int new_track(AgentType type, double length, double width) {
    AgentTrack t;
    t.id = static_cast<int>(log_.tracks.size());
    t.type = type;
    t.length = length;
    t.width = width;
    const auto logged = static_cast<size_t>((c_.steps + c_.record_every - 1) / c_.record_every);
    t.states.resize(logged);  // invalid until recorded
    t.lanes.assign(logged, -1);
    log_.tracks.push_back(std::move(t));
    return log_.tracks.back().id;
  }

  void compute_entry_lanes() {
    for (const Lane& lane : map_.lanes)
      if (lane.predecessors.empty() && !lane.is_connector) entry_lanes_.push_back(lane.id);
  }

  void add_vehicle(int lane, double s, bool bicycle) {
    Vehicle v;
    v.bicycle = bicycle;
    v.track = bicycle ? new_track(AgentType::kBicycle, 1.8, 0.6)
                      : new_track(AgentType::kVehicle, rng_.uniform(4.2f, 5.2f), rng_.uniform(1.75f, 2.05f));
    if (!bicycle && rng_.uniform() < 0.08) {  // a few trucks and buses
      log_.tracks.back().length = rng_.uniform(8.0f, 12.0f);
      log_.tracks.back().width = 2.5;
    }
    v.lane = lane;
    v.s = s;
    v.speed_factor = std::max(0.6, c_.speed_factor_mean + 0.1 * rng_.normal());
    v.desired_speed = rng_.uniform(3.5f, 6.0f);
    v.speed = desired_speed(v) * rng_.uniform(0.5f, 1.0f);
    v.idm.time_headway = rng_.uniform(1.0f, 1.8f);
    v.idm.max_accel = rng_.uniform(1.0f, 2.0f);
    v.next_lane = choose_successor(lane);
    vehicles_.push_back(v);
  }

  // Lanes leading into a junction appear approach_weight times in the draw, so the log starts with
  // the approaches filled as at a busy junction rather than with half the traffic already past it.
  std::vector<int> placement_lanes() const {
    std::vector<char> approaches(map_.lanes.size(), 0);
    for (const Lane& lane : map_.lanes)
      if (lane.is_connector)
        for (int from = lane.predecessors.empty() ? -1 : lane.predecessors.front();
             from >= 0 && !approaches[static_cast<size_t>(from)];) {
          approaches[static_cast<size_t>(from)] = 1;
          const auto& pred = map_.lanes[static_cast<size_t>(from)].predecessors;
          from = pred.empty() ? -1 : pred.front();
        }
    std::vector<int> out;
    for (const Lane& lane : map_.lanes)
      if (!lane.is_connector)
        for (int k = 0; k < (approaches[static_cast<size_t>(lane.id)] ? c_.approach_weight : 1); ++k)
          out.push_back(lane.id);
    return out;
  }

  void place_initial_vehicles() {
    const std::vector<int> road_lanes = placement_lanes();
    for (int i = 0; i < c_.vehicles + c_.bicycles; ++i) {
      const bool bicycle = i >= c_.vehicles;
      int lane = road_lanes[rng_.below(road_lanes.size())];
      if (bicycle)
        while (map_.lanes[static_cast<size_t>(lane)].right >= 0) lane = map_.lanes[static_cast<size_t>(lane)].right;
      const double s =
          rng_.uniform(0.0f, static_cast<float>(map_.lanes[static_cast<size_t>(lane)].centerline.length()));
      if (is_free(lane, s, 12.0)) add_vehicle(lane, s, bicycle);
    }
  }

  void place_pedestrians() {
    if (map_.crosswalks.empty()) return;
    for (int i = 0; i < c_.pedestrians; ++i) {
      Pedestrian p;
      p.track = new_track(AgentType::kPedestrian, rng_.uniform(0.4f, 0.7f), rng_.uniform(0.4f, 0.7f));
      p.crosswalk = static_cast<int>(rng_.below(map_.crosswalks.size()));
      const double len = map_.crosswalks[static_cast<size_t>(p.crosswalk)].walk_path.length();
      p.direction = rng_.uniform() < 0.5 ? 1 : -1;
      p.progress = p.direction > 0 ? 0.0 : len;
      p.speed = rng_.uniform(1.0f, 1.6f);
      p.wait_s = rng_.uniform(0.0f, 20.0f);
      pedestrians_.push_back(p);
    }
  }

  void place_parked() {
    std::vector<int> kerb_lanes;
    for (const Lane& lane : map_.lanes)
      if (!lane.is_connector && lane.right < 0 && lane.centerline.length() > 20) kerb_lanes.push_back(lane.id);
    if (kerb_lanes.empty()) return;
    for (int i = 0; i < c_.parked; ++i) {
      const Lane& lane = map_.lanes[static_cast<size_t>(kerb_lanes[rng_.below(kerb_lanes.size())])];
      const double s = rng_.uniform(10.0f, static_cast<float>(lane.centerline.length() - 10.0));
      const double h = lane.centerline.heading_at(s);
      const Vec2 p = lane.centerline.point_at(s) - 3.2 * Vec2(-std::sin(h), std::cos(h));  // beyond the kerb lane
      Parked parked{new_track(AgentType::kVehicle, rng_.uniform(4.2f, 5.0f), 1.9), {}};
      parked.state.x = p.x();
      parked.state.y = p.y();
      parked.state.heading = h;
      parked.state.valid = true;
      parked_.push_back(parked);
    }
  }

  int choose_successor(int lane) {
    const auto& succ = map_.lanes[static_cast<size_t>(lane)].successors;
    if (succ.empty()) return -1;
    double total = 0;
    std::vector<double> weights;
    for (int s : succ) {
      const double w = map_.lanes[static_cast<size_t>(s)].turn == Lane::Turn::kStraight ? 1.0 : c_.turn_weight;
      weights.push_back(w);
      total += w;
    }
    double pick = rng_.uniform() * total;
    for (size_t i = 0; i < succ.size(); ++i) {
      pick -= weights[i];
      if (pick <= 0) return succ[i];
    }
    return succ.back();
  }

  bool is_free(int lane, double s, double clearance) const {
    for (const Vehicle& v : vehicles_)
      if (v.active && v.lane == lane && std::abs(v.s - s) < clearance) return false;
    return true;
  }

  // The nearest obstacle ahead along the path: vehicles, the stop line of a red light, of an
  // all-way stop not yet served, or of a junction where others have the right of way, and a
  // crosswalk with someone on it.
  Ahead obstacle_ahead(const Vehicle& me, double now) const {
    Ahead ahead;
    const double my_length = log_.tracks[static_cast<size_t>(me.track)].length;
    auto consider = [&](double distance, double speed, Obstacle kind) {
      if (distance < ahead.gap) ahead = {distance, speed, kind, ahead.stop_sign_line};
    };
    double offset = -me.s;  // arc length of the current path lane's start relative to me
    int lane = me.lane;
    int next = me.next_lane;
    for (int hop = 0; hop < 3 && lane >= 0 && offset < kLookahead; ++hop) {
      for (int k : lane_members_[static_cast<size_t>(lane)]) {  // sorted by s: the first ahead is the leader
        const Vehicle& o = vehicles_[static_cast<size_t>(k)];
        const double d = offset + o.s;
        if (&o == &me || d <= 0) continue;
        consider(d - 0.5 * (my_length + log_.tracks[static_cast<size_t>(o.track)].length), o.speed, Obstacle::kVehicle);
        break;
      }
      for (const auto& [cw, s_cw] : crossings_[static_cast<size_t>(lane)])
        if (crosswalk_occupied(cw) && offset + s_cw - 3.0 > 0)
          consider(offset + s_cw - 3.0 - 0.5 * my_length, 0.0, Obstacle::kCrosswalk);
      const Lane& l = map_.lanes[static_cast<size_t>(lane)];
      const double end = offset + l.centerline.length();
      const double stop = end - kStopLineSetback - 0.5 * my_length;
      if (next >= 0 && !l.is_connector && map_.lanes[static_cast<size_t>(next)].is_connector && stop > -0.5) {
        const Obstacle line = stop_line_rule(me, hop == 0, next, stop, now);
        if (line != Obstacle::kNone) consider(std::max(stop, 0.01), 0.0, line);
        if (hop == 0 && map_.lanes[static_cast<size_t>(next)].signal < 0) ahead.stop_sign_line = stop;
      }
      offset = end;
      lane = next;
      next = lane >= 0 && !map_.lanes[static_cast<size_t>(lane)].successors.empty()
                 ? map_.lanes[static_cast<size_t>(lane)].successors.front()
                 : -1;
    }
    return ahead;
  }

  // Whether the stop line before `connector` holds me, and why (kNone: I may enter).
  Obstacle stop_line_rule(const Vehicle& me, bool my_lane, int connector, double stop, double now) const {
    const Lane& c = map_.lanes[static_cast<size_t>(connector)];
    if (c.signal >= 0) {
      const LightState light = map_.light_of_lane(connector, now);
      const bool can_stop = me.speed * me.speed / (2 * me.idm.comfort_decel) < stop + 1.0;
      if (light == LightState::kRed || (light == LightState::kYellow && can_stop)) return Obstacle::kRedLight;
    } else if (!(my_lane && me.stopped_at_line)) {
      return Obstacle::kStopSign;
    }
    return stop < kGiveWayRange && must_give_way(me, connector, now) ? Obstacle::kGiveWay : Obstacle::kNone;
  }

  // Right of way before entering `connector`: nobody enters while a crossing connector is occupied
  // before its conflict point; a left turn on green gives way to oncoming straight or right-turning
  // traffic less than kGiveWayGapSeconds from its line; at an all-way stop the vehicle that stopped
  // first goes first (ties: lower track id).
  bool must_give_way(const Vehicle& me, int connector, double now) const {
    const Lane& mine = map_.lanes[static_cast<size_t>(connector)];
    for (const Conflict& k : conflicts_[static_cast<size_t>(connector)]) {
      for (int idx : lane_members_[static_cast<size_t>(k.other)])
        if (vehicles_[static_cast<size_t>(idx)].s < k.other_s + kConflictClearance) return true;
      const Lane& theirs = map_.lanes[static_cast<size_t>(k.other)];
      for (int pred : theirs.predecessors)
        for (int idx : lane_members_[static_cast<size_t>(pred)]) {
          const Vehicle& o = vehicles_[static_cast<size_t>(idx)];
          if (o.next_lane != k.other) continue;
          if (mine.signal >= 0) {
            const double to_line = map_.lanes[static_cast<size_t>(pred)].centerline.length() - o.s;
            const bool oncoming = mine.turn == Lane::Turn::kLeft && theirs.turn != Lane::Turn::kLeft &&
                                  map_.light_of_lane(k.other, now) == LightState::kGreen;
            if (oncoming && to_line < std::max(o.speed, 1.0) * kGiveWayGapSeconds) return true;
          } else if (o.stopped_at_line && (o.line_stop_time < me.line_stop_time ||
                                           (o.line_stop_time == me.line_stop_time && o.track < me.track))) {
            return true;
          }
        }
    }
    return false;
  }

  bool crosswalk_occupied(int cw) const {
    for (const Pedestrian& p : pedestrians_)
      if (p.crosswalk == cw && p.walking) return true;
    return false;
  }

  // lane_members_[lane] = indices of the active vehicles on it, by increasing s.
  void bucket_vehicles_by_lane() {
    for (auto& members : lane_members_) members.clear();
    for (size_t i = 0; i < vehicles_.size(); ++i)
      if (vehicles_[i].active) lane_members_[static_cast<size_t>(vehicles_[i].lane)].push_back(static_cast<int>(i));
    for (auto& members : lane_members_)
      std::sort(members.begin(), members.end(), [&](int a, int b) {
        return vehicles_[static_cast<size_t>(a)].s < vehicles_[static_cast<size_t>(b)].s;
      });
  }

  void step_vehicles(double now) {
    bucket_vehicles_by_lane();
    std::vector<double> accel(vehicles_.size(), 0.0);
    std::vector<Obstacle> cause(vehicles_.size(), Obstacle::kNone);
    std::vector<char> at_stop_line(vehicles_.size(), 0);
    for (size_t i = 0; i < vehicles_.size(); ++i) {
      const Vehicle& v = vehicles_[i];
      if (!v.active) continue;
      const Ahead ahead = obstacle_ahead(v, now);
      accel[i] = std::clamp(idm_acceleration(v.idm, v.speed, desired_speed(v), ahead.gap, v.speed - ahead.speed),
                            -kMaxDecel, v.idm.max_accel);
      cause[i] = ahead.kind;
      at_stop_line[i] = ahead.stop_sign_line < kAtLineDistance;
    }
    for (size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& v = vehicles_[i];
      if (!v.active) continue;
      v.speed = std::max(0.0, v.speed + accel[i] * c_.dt);
      v.s += v.speed * c_.dt;
      advance_lateral(v);
      note_rest(v, cause[i], now, at_stop_line[i] != 0);
      while (v.active && v.s > map_.lanes[static_cast<size_t>(v.lane)].centerline.length()) {
        v.s -= map_.lanes[static_cast<size_t>(v.lane)].centerline.length();
        if (v.next_lane < 0) {
          v.active = false;
          break;
        }
        v.lane = v.next_lane;
        v.next_lane = choose_successor(v.lane);
        v.stopped_at_line = false;
        note_lane_entered(v.lane);
      }
      if (v.active && !v.bicycle) maybe_change_lane(v, accel[i]);
    }
  }

  // Counts a vehicle coming to rest by what held it; at an all-way stop's line it is now served.
  void note_rest(Vehicle& v, Obstacle cause, double now, bool at_stop_line) {
    if (v.speed < kAtRestSpeed && at_stop_line && !v.stopped_at_line) {
      v.stopped_at_line = true;
      v.line_stop_time = now;
    }
    if (cause == Obstacle::kGiveWay && v.held_by != Obstacle::kGiveWay && v.speed < kMovingAgainSpeed)
      ++events_.give_way_waits;
    v.held_by = cause;
    if (v.at_rest ? v.speed < kMovingAgainSpeed : v.speed >= kAtRestSpeed) return;
    v.at_rest = !v.at_rest;
    if (!v.at_rest) return;
    switch (cause) {
      case Obstacle::kRedLight: ++events_.red_light_stops; break;
      case Obstacle::kStopSign: ++events_.stop_sign_stops; break;
      case Obstacle::kCrosswalk: ++events_.crosswalk_stops; break;
      case Obstacle::kVehicle: ++events_.queue_stops; break;
      case Obstacle::kGiveWay:  // counted as a wait above, whether or not it came to rest for it
      case Obstacle::kNone: break;
    }
  }

  void note_lane_entered(int lane) {
    const Lane& l = map_.lanes[static_cast<size_t>(lane)];
    if (!l.is_connector) return;
    ++(l.turn == Lane::Turn::kLeft    ? events_.left_turns
       : l.turn == Lane::Turn::kRight ? events_.right_turns
                                      : events_.straight_crossings);
  }

  // Turning connectors carry a lower limit, so drivers slow down through turns.
  // Within 25 m of a slower connector the driver already aims for its speed.
  double desired_speed(const Vehicle& v) const {
    if (v.bicycle) return v.desired_speed;
    const Lane& lane = map_.lanes[static_cast<size_t>(v.lane)];
    double limit = lane.speed_limit;
    if (v.next_lane >= 0 && lane.centerline.length() - v.s < 25.0)
      limit = std::min(limit, map_.lanes[static_cast<size_t>(v.next_lane)].speed_limit);
    return limit * v.speed_factor;
  }

  void advance_lateral(Vehicle& v) const {
    if (v.lateral == 0) return;
    const double step = v.lateral_rate * c_.dt;
    v.lateral = std::abs(v.lateral) <= std::abs(step) ? 0.0 : v.lateral - step;
    if (v.lateral == 0) v.lateral_rate = 0;
  }

  void maybe_change_lane(Vehicle& v, double accel) {
    const Lane& l = map_.lanes[static_cast<size_t>(v.lane)];
    if (l.is_connector || v.lateral != 0 || v.s > l.centerline.length() - 20) return;
    const double rate = c_.lane_change_per_s * (accel < -0.5 && v.speed < v.desired_speed - 3 ? 6.0 : 1.0);
    if (rng_.uniform() > rate * c_.dt) return;
    const int target = rng_.uniform() < 0.5 ? l.left : l.right;
    if (target < 0) return;
    const Lane& t = map_.lanes[static_cast<size_t>(target)];
    double s = 0, lateral = 0;
    t.centerline.project(l.centerline.point_at(v.s), s, lateral);
    if (!is_free(target, s, 10.0 + v.speed)) return;
    v.lane = target;
    v.s = s;
    v.lateral = lateral;
    v.lateral_rate = lateral / kLaneChangeSeconds;
    v.next_lane = choose_successor(target);
    v.stopped_at_line = false;
    ++events_.lane_changes;
  }

  void step_pedestrians(double now) {
    for (Pedestrian& p : pedestrians_) {
      const Crosswalk& cw = map_.crosswalks[static_cast<size_t>(p.crosswalk)];
      if (!p.walking) {
        p.wait_s -= c_.dt;
        const bool walk_phase =
            cw.signal < 0 || map_.signals[static_cast<size_t>(cw.signal)].state_at(now) == LightState::kRed;
        if (p.wait_s <= 0 && walk_phase) p.walking = true;
        continue;
      }
      p.progress += p.direction * p.speed * c_.dt;
      const double len = cw.walk_path.length();
      if (p.progress <= 0 || p.progress >= len) {
        p.progress = std::clamp(p.progress, 0.0, len);
        p.direction = -p.direction;
        p.walking = false;
        p.wait_s = rng_.uniform(5.0f, 25.0f);
      }
    }
  }

  void spawn_inflow() {
    for (int lane : entry_lanes_)
      if (rng_.uniform() < c_.inflow_per_lane_s * c_.dt && is_free(lane, 0.0, 20.0)) add_vehicle(lane, 0.0, false);
  }

  void step_once(double now) {
    step_vehicles(now);
    step_pedestrians(now);
    spawn_inflow();
  }

  void record() {
    const size_t now = static_cast<size_t>(recorded_steps_);
    for (const Vehicle& v : vehicles_) {
      if (!v.active) continue;
      const Polyline::Pose pose = map_.lanes[static_cast<size_t>(v.lane)].centerline.pose_at(v.s);
      const Vec2 p = pose.point + v.lateral * Vec2(-pose.direction.y(), pose.direction.x());
      double heading = pose.heading;
      Vec2 direction = pose.direction;
      if (v.lateral_rate != 0) {  // drifting across during a lane change
        heading = wrap_angle(heading + std::atan2(-v.lateral_rate, std::max(v.speed, 0.5)));
        direction = {std::cos(heading), std::sin(heading)};
      }
      AgentState& s = log_.tracks[static_cast<size_t>(v.track)].states[now];
      s = {p.x(), p.y(), heading, v.speed * direction.x(), v.speed * direction.y(), 0, 0, 0, true};
      log_.tracks[static_cast<size_t>(v.track)].lanes[now] = v.lane;
    }
    for (const Pedestrian& p : pedestrians_) {
      const Polyline& path = map_.crosswalks[static_cast<size_t>(p.crosswalk)].walk_path;
      const Vec2 q = path.point_at(p.progress);
      const double heading = wrap_angle(path.heading_at(p.progress) + (p.direction > 0 ? 0.0 : M_PI));
      const double speed = p.walking ? p.speed : 0.0;
      log_.tracks[static_cast<size_t>(p.track)].states[now] = {
          q.x(), q.y(), heading, speed * std::cos(heading), speed * std::sin(heading), 0, 0, 0, true};
    }
    for (const Parked& p : parked_) log_.tracks[static_cast<size_t>(p.track)].states[now] = p.state;
    ++recorded_steps_;
  }

  WorldLog log_;  // first: map_ refers into it
  const RoadMap& map_;
  const TrafficConfig& c_;
  Rng& rng_;
  std::vector<std::vector<std::pair<int, double>>> crossings_;
  std::vector<std::vector<Conflict>> conflicts_;
  TrafficEvents events_;
  std::vector<int> entry_lanes_;
  std::vector<Vehicle> vehicles_;
  std::vector<std::vector<int>> lane_members_ = std::vector<std::vector<int>>(map_.lanes.size());
  std::vector<Pedestrian> pedestrians_;
  std::vector<Parked> parked_;
  int recorded_steps_ = 0;
};

}  // namespace

WorldLog simulate_traffic(RoadMap map, const TrafficConfig& config, Rng& rng, TrafficEvents* events) {
  Simulation simulation(std::move(map), config, rng);
  WorldLog log = simulation.run();
  if (events != nullptr) *events = simulation.events();
  return log;
}

}  // namespace up::world
