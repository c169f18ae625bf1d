// The cost GameFormer-Planner's path planner gives each lattice path (ref/gameformer_planner_loop.md
// §2.6-2.8): curvature of the first 100 points, the lane's distance from the ego (×5 when staying in
// lane), the target bonus for a full-length path clear of moving vehicles, static obstacles on the
// path, and leaving the road where a lane has no neighbour. The lowest total wins.
#pragma once

#include "core/simulation/planning_stack/route_lanes.h"

#include <vector>

namespace up::sim {

struct PathCostWeights {
  static constexpr double kObstacle = 10.0;
  static constexpr double kOutOfBounds = 2.0;
  static constexpr double kLane = 1.0;
  static constexpr double kCurvature = 0.1;
  static constexpr double kTarget = -5.0;
};

// What the path planner avoids (§2.6), boxes in the global frame.
struct PathObstacles {
  std::vector<OrientedBox> static_boxes;  // parked vehicles (< 0.01 m/s) and static objects
  std::vector<OrientedBox> moving_vehicles;
};

// The shared facts of one planning step's cost.
struct PathCostContext {
  const RouteLanes* route = nullptr;
  const PathObstacles* obstacles = nullptr;
  bool stay_in_lane = false;    // §2.7 just_stay_current
  double longest_length = 0.0;  // m, the longest candidate polyline (self.path_len)
};

struct PathCost {
  double curvature = 0.0;      // 1/m, max |κ| over the first 100 points (NaN on repeated points)
  double lane = 0.0;           // m, the candidate's distance from the ego (×5 when staying in lane)
  double target = 0.0;         // 1 or 0
  double obstacle = 0.0;       // 1 or 0
  double out_of_bounds = 0.0;  // 1 or 0
  double total() const;
};

// points: the lattice path (at least 2 points); lanes, distance and length: its candidate polyline's.
PathCost path_cost(const std::vector<Vec2>& points, const std::vector<int>& lanes, double distance, double length,
                   const PathCostContext& context);

// max over the points of |x'y'' - x''y'| / (x'^2 + y'^2)^1.5 with numpy.gradient's derivatives by
// index (central inside, one-sided at the ends); NaN where the points repeat.
double max_curvature(const std::vector<Vec2>& points);

}  // namespace up::sim
