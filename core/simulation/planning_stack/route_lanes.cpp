#include "core/simulation/planning_stack/route_lanes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace up::sim {
namespace {

// The strip's edge `offset` metres left of the points (negative: right), normal of the adjacent segment.
std::vector<Vec2> shifted(const std::vector<Vec2>& points, double offset) {
  std::vector<Vec2> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const size_t a = i == 0 ? 0 : i - 1, b = i == 0 ? 1 : i;
    const Vec2 d = points[b] - points[a];
    out[i] = points[i] + (offset / norm(d)) * Vec2{-d.y, d.x};
  }
  return out;
}

}  // namespace

std::vector<Vec2> resample(const Polyline& line, double spacing) {
  std::vector<Vec2> out;
  const double length = line.length();
  const int whole = static_cast<int>(std::floor(length / spacing + 1e-9));
  for (int i = 0; i <= whole; ++i) out.push_back(line.pose_at(spacing * i).position());
  if (length - spacing * whole > 1e-6) out.push_back(line.points().back());
  return out;
}

RouteLanes::RouteLanes(const RoadMap& map, const std::vector<int>& route_lanes)
    : map_(&map), index_of_lane_(map.lanes().size(), -1) {
  std::vector<int> roadblocks;
  for (int id : route_lanes) {
    if (id < 0 || id >= static_cast<int>(map.lanes().size()))
      throw std::invalid_argument("route lane " + std::to_string(id) + " is not on the map (" +
                                  std::to_string(map.lanes().size()) + " lanes)");
    const int block = map.lane(id).roadblock;
    if (std::find(roadblocks.begin(), roadblocks.end(), block) == roadblocks.end()) roadblocks.push_back(block);
  }
  for (int block : roadblocks) {
    std::vector<int> ids;
    for (const Lane& lane : map.lanes()) {
      if (lane.roadblock != block) continue;
      ids.push_back(lane.id);
      const world::Lane& world_lane = map.world().lanes[static_cast<size_t>(lane.id)];
      RouteLane r;
      r.id = lane.id;
      r.baseline = resample(lane.baseline, kBaselineSpacing);
      r.left_boundary = shifted(r.baseline, 0.5 * lane.width);
      r.right_boundary = shifted(r.baseline, -0.5 * lane.width);
      r.has_left_neighbor = world_lane.left >= 0;
      r.has_right_neighbor = world_lane.right >= 0;
      r.successors = lane.successors;
      r.speed_limit = lane.speed_limit;
      r.traffic_light = lane.traffic_light;
      index_of_lane_[static_cast<size_t>(lane.id)] = static_cast<int>(lanes_.size());
      lanes_.push_back(std::move(r));
    }
    blocks_.push_back(std::move(ids));
  }
}

bool RouteLanes::on_route(int lane) const {
  return lane >= 0 && lane < static_cast<int>(index_of_lane_.size()) && index_of_lane_[static_cast<size_t>(lane)] >= 0;
}

const RouteLane& RouteLanes::lane(int id) const {
  if (!on_route(id)) throw std::out_of_range("lane " + std::to_string(id) + " is not in a route roadblock");
  return lanes_[static_cast<size_t>(index_of_lane_[static_cast<size_t>(id)])];
}

double RouteLanes::distance_to_lane(Vec2 p, int id) const { return map_->distance_to_lane(p, map_->lane(id)); }

}  // namespace up::sim
