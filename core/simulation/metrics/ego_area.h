// Where the ego box is relative to the lanes, as nuPlan's metrics classify it: in several lanes at
// once (a lane change in progress), partly off the drivable area, or inside an intersection.
#pragma once

#include "core/simulation/scenario/road_map.h"
#include "core/simulation/scenario/vehicle.h"

namespace up::sim {

struct EgoArea {
  bool in_multiple_lanes = false;  // >= 2 lanes each hold a corner, none holds all four
  bool non_drivable = false;       // some corner lies outside the drivable area
  bool in_intersection = false;    // the centre lies on a lane connector
};

EgoArea classify_ego_area(const OrientedBox& ego, const RoadMap& map);

}  // namespace up::sim
