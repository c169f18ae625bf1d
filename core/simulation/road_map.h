// The map a closed-loop scenario runs on, in the shape of nuPlan's vector map: lanes (and lane
// connectors inside intersections) with a baseline, a constant width, a speed limit and successor
// links; each lane belongs to a roadblock (the set of parallel lanes a route is made of). The
// drivable area is the union of the lane strips and of extra drivable polygons (intersection
// areas, as nuPlan's roadblock-connector polygons cover the whole junction).
#pragma once

#include "core/simulation/geometry.h"

#include <optional>
#include <string>
#include <vector>

namespace up::sim {

struct Lane {
  int id = 0;
  int roadblock = 0;           // lanes of one roadblock are parallel alternatives of a route
  bool is_connector = false;   // a lane connector inside an intersection
  Polyline baseline;           // centreline in the direction of travel
  double width = 3.5;
  double speed_limit = 13.4;   // m/s; for a connector the max of its neighbours' limits
  std::vector<int> successors;
  int traffic_light = -1;      // index into Scenario::traffic_light_states, -1 if none
};

struct Crosswalk {
  Polygon outline;
};

class RoadMap {
 public:
  RoadMap() = default;
  RoadMap(std::vector<Lane> lanes, std::vector<Crosswalk> crosswalks, std::vector<Polygon> drivable_polygons = {});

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
  std::vector<Lane> lanes_;
  std::vector<Bounds> bounds_;  // (lanes,) for cheap rejection
  std::vector<Crosswalk> crosswalks_;
  std::vector<Polygon> drivable_polygons_;
};

}  // namespace up::sim
