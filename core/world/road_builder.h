// Procedural road networks: a curved multi-lane road, or a 3- or 4-way junction whose arms are
// curved multi-lane roads, with turn connectors, fixed-time signals and crosswalks. Right-hand
// traffic; lanes are cut into segments of 40–70 m (nuPlan-like granularity) with successor links.
#pragma once

#include "core/tensor/random.h"
#include "core/world/road_map.h"

namespace up::world {

enum class Layout { kStraightRoad, kThreeWay, kFourWay };

struct RoadLayoutConfig {
  Layout layout = Layout::kFourWay;
  int lanes_per_direction = 2;    // 1..3
  double lane_width = 3.5;        // m
  double arm_length = 140.0;      // m, from the junction edge outwards
  double max_curvature = 0.004;   // 1/m, |curvature| of each arm is drawn up to this
  double junction_radius = 14.0;  // m, where arms start
  double speed_limit = 13.9;      // m/s on roads and straight connectors
  double left_turn_speed =
      0.45;  // × speed_limit on left-turn connectors (≈ 6 m/s at 50 km/h: 2.5 m/s² on a 15 m radius)
  double right_turn_speed = 0.35;   // × speed_limit on the tighter right turns (≈ 5 m/s on a 9 m radius)
  bool signalized = true;           // junction signals (the straight road's crosswalk has none)
  bool mid_block_crosswalk = true;  // straight road only
};

RoadMap build_road_map(const RoadLayoutConfig& config, Rng& rng);

}  // namespace up::world
