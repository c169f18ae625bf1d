// The synthetic world's map (core/world/road_map.h: the one the training scenes are built on) as
// the closed-loop metrics query it, in the shape of nuPlan's vector map: each world lane (or lane
// connector inside the junction) as a strip of constant width around its centreline, with its
// speed limit, successors, roadblock and signal. The drivable area is the union of the lane strips
// and of the junction polygon (the convex hull of the connectors' strips, as nuPlan's intersection
// polygons cover the whole junction). The world map itself stays available for the feature builder.
#pragma once

#include "core/simulation/scenario/geometry.h"
#include "core/world/road_map.h"

#include <optional>
#include <string>
#include <vector>

namespace up::sim {

// A view of world::Lane `id` for the metrics.
struct Lane {
  int id = 0;
  int roadblock = 0;          // lanes of one roadblock are parallel alternatives of a route
  bool is_connector = false;  // a lane connector inside an intersection
  Polyline baseline;          // centreline in the direction of travel
  double width = 3.5;
  double speed_limit = 13.4;  // m/s
  std::vector<int> successors;
  int traffic_light = -1;  // the world's signal = index into a frame of Scenario::traffic_lights, -1 if none
};

struct Crosswalk {
  Polygon outline;
};

class RoadMap {
 public:
  RoadMap() = default;
  // Every lane `lane_width` wide (the world's layouts have one width per map).
  RoadMap(world::RoadMap map, double lane_width);

  const world::RoadMap& world() const { return world_; }
  const std::vector<Lane>& lanes() const { return lanes_; }
  const std::vector<Crosswalk>& crosswalks() const { return crosswalks_; }
  const std::vector<Polygon>& drivable_polygons() const { return drivable_polygons_; }
  const Lane& lane(int id) const;  // throws naming the id when unknown

  // Distance from p to the lane strip (0 inside it).
  double distance_to_lane(Vec2 p, const Lane& lane) const;
  // Distance from p to the drivable area (0 when inside some lane).
  double distance_to_drivable_area(Vec2 p) const;
  // Lanes whose strip contains p.
  std::vector<int> lanes_containing(Vec2 p) const;
  // The lane containing p whose heading is closest to `heading`; nullopt off the map.
  std::optional<int> best_lane(Vec2 p, double heading) const;

 private:
  struct Bounds {
    Vec2 low, high;  // axis-aligned box of the lane strip
    double distance(Vec2 p) const;
  };
  world::RoadMap world_;
  std::vector<Lane> lanes_;
  std::vector<Bounds> bounds_;  // (lanes,) for cheap rejection
  std::vector<Crosswalk> crosswalks_;
  std::vector<Polygon> drivable_polygons_;
};

}  // namespace up::sim
