#include "core/world/dataset_style.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace up::world {

DatasetStyle dataset_style_from_name(std::string_view name) {
  if (name == "nuplan") return DatasetStyle::kNuplan;
  if (name == "waymo") return DatasetStyle::kWaymo;
  if (name == "lyft") return DatasetStyle::kLyft;
  throw std::invalid_argument("unknown dataset style '" + std::string(name) + "' (expected nuplan, waymo or lyft)");
}

PairSource pair_source_of(DatasetStyle style) {
  switch (style) {
    case DatasetStyle::kNuplan: return PairSource::kNuplan;
    case DatasetStyle::kWaymo: return PairSource::kWaymo;
    case DatasetStyle::kLyft: return PairSource::kLyft;
  }
  return PairSource::kUnknown;
}

StyleProfile style_profile(DatasetStyle style) {
  StyleProfile p;
  switch (style) {
    case DatasetStyle::kNuplan:
      p.native_dt = 0.05;
      p.scene_seconds = 10.1;  // 2 s past + t0 + 8 s future at 10 Hz
      p.layout_weights = {0.2, 0.3, 0.5};
      p.global_offset = {664000.0, 3997000.0};
      p.position_noise = 0.02;
      p.traffic.vehicles = 30;
      p.traffic.pedestrians = 8;
      p.traffic.parked = 4;
      p.traffic.turn_weight = 1.5;
      p.arm_length = 160.0;
      p.traffic.approach_weight = 3;
      p.junction_radius_low = 14.0;
      p.junction_radius_high = 20.0;
      break;
    case DatasetStyle::kWaymo:
      p.native_dt = 0.1;
      p.scene_seconds = 20.0;
      p.layout_weights = {0.1, 0.3, 0.6};
      p.speed_limit_low = 11.0;
      p.speed_limit_high = 18.0;
      p.global_offset = {-7800.0, -6700.0};
      p.position_noise = 0.03;
      p.heading_noise = 0.008;
      p.traffic.vehicles = 40;
      p.traffic.pedestrians = 10;
      p.traffic.parked = 2;
      p.traffic.turn_weight = 3.0;
      p.keep_straight_pairs = 0.1;
      p.arm_length = 200.0;
      p.traffic.approach_weight = 4;
      p.junction_radius_low = 15.0;
      p.junction_radius_high = 22.0;
      p.traffic.lane_change_per_s = 0.04;
      break;
    case DatasetStyle::kLyft:
      p.native_dt = 0.1;
      p.scene_seconds = 25.0;
      p.layout_weights = {0.5, 0.3, 0.2};
      p.min_lanes = 1;
      p.max_lanes = 2;
      p.speed_limit_low = 11.0;
      p.speed_limit_high = 15.0;
      p.global_offset = {-660.0, 1070.0};
      p.global_offset_spread = 1500.0;
      p.position_noise = 0.08;
      p.heading_noise = 0.02;
      p.traffic.vehicles = 25;
      p.traffic.pedestrians = 5;
      p.traffic.parked = 4;
      p.traffic.turn_weight = 1.0;
      p.keep_straight_pairs = 0.25;
      p.arm_length = 180.0;
      p.traffic.approach_weight = 3;
      p.junction_radius_low = 12.0;
      p.junction_radius_high = 18.0;
      p.traffic.lane_change_per_s = 0.02;
      p.traffic.speed_factor_mean = 0.95;
      break;
  }
  p.traffic.dt = p.native_dt;
  p.traffic.warmup_steps = static_cast<int>(std::lround(5.0 / p.native_dt));
  p.traffic.steps = static_cast<int>(std::lround(p.scene_seconds / p.native_dt)) + 1;
  p.traffic.record_every = static_cast<int>(std::lround(0.1 / p.native_dt));  // logs at 10 Hz, as nuPlan subsamples
  return p;
}

}  // namespace up::world
