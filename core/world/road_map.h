// The road network of one synthetic (or imported) world: lane centrelines with connectivity,
// speed limits and traffic signals, crosswalks, and roadblocks (the lanes of one direction of one
// road segment, as in nuPlan). This is what the feature builder and the closed-loop simulator read.
//
// Ids are indices: lanes[i].id == i, signals[k] is referred to by Lane::signal.
#pragma once

#include "core/world/polyline.h"

#include <vector>

namespace up::world {

enum class LightState : int { kGreen = 0, kYellow = 1, kRed = 2, kUnknown = 3 };  // nuPlan's enum order

// A fixed-time signal: green, then yellow, then red, repeating; offset shifts the cycle start.
struct TrafficSignal {
  double green_s = 25.0;
  double yellow_s = 3.0;
  double red_s = 30.0;
  double offset_s = 0.0;

  LightState state_at(double time_s) const;
};

struct Lane {
  int id = 0;
  Polyline centerline;          // direction of travel
  double speed_limit = 13.9;    // m/s
  std::vector<int> successors;  // lanes whose start is this lane's end
  std::vector<int> predecessors;
  int left = -1;  // same-direction neighbour lanes (lane change targets), -1 none
  int right = -1;
  int roadblock = 0;          // lanes of one direction of one road segment share a roadblock
  bool is_connector = false;  // inside an intersection
  int signal = -1;            // controlling signal (connectors at signalised junctions), -1 none
  enum class Turn { kStraight, kLeft, kRight } turn = Turn::kStraight;  // for connectors
};

struct Crosswalk {
  std::vector<Vec2> ring;  // closed exterior ring (first point repeated last)
  Polyline walk_path;      // the line a pedestrian follows across (side to side)
  int signal = -1;         // the crossed road's signal: pedestrians walk while it is red
};

struct RoadMap {
  std::vector<Lane> lanes;
  std::vector<Crosswalk> crosswalks;
  std::vector<TrafficSignal> signals;

  LightState light_of_lane(int lane, double time_s) const;  // kUnknown without a signal
  // Lanes with any centreline vertex within radius of p.
  std::vector<int> lanes_near(const Vec2& p, double radius) const;
  // The lane whose centreline is closest to p among those within 30° of heading (-1 if none).
  int match_lane(const Vec2& p, double heading) const;
};

// Moves every map coordinate by offset (logs carry large global coordinates; the map must match).
void translate_map(RoadMap& map, const Vec2& offset);

}  // namespace up::world
