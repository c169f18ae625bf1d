// Lead-obstacle search along a path, shared by the IDM agents, the IDM planner and PDM-Closed:
// the nearest obstacle whose box reaches into the corridor (the path ahead, buffered by half the
// follower's width), with its bumper gap and its speed along the path.
#pragma once

#include "core/simulation/scenario/scenario.h"

#include <vector>

namespace up::sim {

struct PathObstacle {
  OrientedBox box;
  Vec2 velocity;  // zero for static obstacles and red lights
  int id = 0;     // the track id; negative for red-light stop lines
  AgentType type = AgentType::kVehicle;
};

struct Lead {
  bool found = false;
  double gap = 0.0;       // m from the follower's front to the obstacle's nearest point along the path
  double velocity = 0.0;  // obstacle speed projected on the path heading
  int id = -1;
};

struct Corridor {
  const Polyline* path = nullptr;
  double front_s = 0.0;     // arc length of the follower's front bumper
  double half_width = 1.0;  // follower's half width
  double lookahead = 80.0;  // m beyond front_s
};

Lead find_lead(const Corridor& corridor, const std::vector<PathObstacle>& obstacles);

// The obstacles reaching into the corridor of `path` between arc lengths [s_low, s_high], with
// where they start along it. Independent of the follower's position, so one table serves every
// follower on the same path at the same time (PDM-Closed's five speed policies).
struct CorridorHit {
  double min_s = 0.0;     // smallest arc length of the obstacle's corners
  double centre_s = 0.0;  // arc length of its centre
  double velocity = 0.0;  // along the path
  int id = 0;
};
std::vector<CorridorHit> corridor_hits(const Polyline& path, double s_low, double s_high, double half_width,
                                       const std::vector<PathObstacle>& obstacles);
// The nearest hit whose centre is ahead of front_s.
Lead nearest_ahead(const std::vector<CorridorHit>& hits, double front_s);

// A thin static box across a lane at arc length s (a stop line for a red light).
OrientedBox stop_line_box(const Polyline& path, double s, double width);

}  // namespace up::sim
