#include "core/simulation/metrics/ego_area.h"

#include <algorithm>
#include <set>

namespace up::sim {

EgoArea classify_ego_area(const OrientedBox& ego, const RoadMap& map) {
  EgoArea area;
  std::set<int> lanes_with_corner;
  std::vector<std::vector<int>> corner_lanes;
  for (const Vec2& corner : ego.corners()) {
    std::vector<int> ids = map.lanes_containing(corner);
    if (ids.empty() && map.distance_to_drivable_area(corner) > 0.0) area.non_drivable = true;
    lanes_with_corner.insert(ids.begin(), ids.end());
    corner_lanes.push_back(std::move(ids));
  }
  bool one_lane_holds_all = false;
  for (int id : lanes_with_corner) {
    bool all = true;
    for (const auto& ids : corner_lanes) all = all && std::find(ids.begin(), ids.end(), id) != ids.end();
    one_lane_holds_all = one_lane_holds_all || all;
  }
  area.in_multiple_lanes = lanes_with_corner.size() >= 2 && !one_lane_holds_all;
  for (int id : map.lanes_containing(ego.center.position()))
    area.in_intersection = area.in_intersection || map.lane(id).is_connector;
  return area;
}

}  // namespace up::sim
