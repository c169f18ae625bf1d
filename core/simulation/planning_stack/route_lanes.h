// The route as GameFormer-Planner's path planner sees it (ref/gameformer_planner_loop.md §1 step 0,
// §2.1-2.3): the route's roadblocks in route order, and every lane of them (nuPlan's "interior
// edges": lanes and lane connectors alike) with its baseline resampled at nuPlan's 0.25 m point
// spacing, so that the planner's point-count rules (length = 0.25 m per point, target indices,
// the first 100 points ≈ 25 m, every 10th point for the spline) mean what they mean on nuPlan's
// maps; our world's centrelines have 1 m vertices. Built once per scenario.
#pragma once

#include "core/simulation/scenario/road_map.h"

#include <vector>

namespace up::sim {

inline constexpr double kBaselineSpacing = 0.25;  // m between baseline points (nuPlan's maps)

struct RouteLane {
  int id = 0;
  std::vector<Vec2> baseline;       // (n,) direction of travel, kBaselineSpacing apart, both ends kept
  std::vector<Vec2> left_boundary;  // the strip's left edge (half the lane width left of the baseline)
  std::vector<Vec2> right_boundary;
  bool has_left_neighbor = false;  // a same-direction lane on that side (nuPlan's adjacent_edges)
  bool has_right_neighbor = false;
  std::vector<int> successors;  // every successor on the map, on the route or not
  double speed_limit = 0.0;     // m/s
  int traffic_light = -1;       // index into a frame's lights, -1 without a signal
};

class RouteLanes {
 public:
  // route_lanes: the scenario's connected lane chain; its roadblocks (deduplicated, in order) are
  // the route. Throws std::invalid_argument naming the lane when it is not on the map.
  RouteLanes(const RoadMap& map, const std::vector<int>& route_lanes);

  // (route blocks,) each the ids of its lanes in map order.
  const std::vector<std::vector<int>>& blocks() const { return blocks_; }
  bool on_route(int lane) const;
  const RouteLane& lane(int id) const;  // a lane of a route block; throws otherwise
  // Distance from p to the lane's strip polygon (0 inside), as shapely's polygon.distance(point).
  double distance_to_lane(Vec2 p, int id) const;

 private:
  const RoadMap* map_;
  std::vector<std::vector<int>> blocks_;
  std::vector<int> index_of_lane_;  // (map lanes,) index into lanes_, -1 off the route
  std::vector<RouteLane> lanes_;
};

// Points along the polyline every `spacing` metres from its start, the end point kept last.
std::vector<Vec2> resample(const Polyline& line, double spacing);

}  // namespace up::sim
