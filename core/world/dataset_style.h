// The three synthetic "datasets" and their character. Each style fixes the native log rate, the
// scene length, the road layouts drawn, traffic density and maneuver mix, the global coordinate
// offset of its logs and the observation noise, so the multi-dataset path sees real differences:
//
//   style   native rate  scene   layouts (straight/3-way/4-way)  offset (m)          noise σ (m, AR(1))  turn weight  straight pairs kept
//   nuplan  20 Hz        10.1 s  0.2 / 0.3 / 0.5                  ~ 6.6e5, 3.99e6 UTM 0.02                1.5          (scenes: turning egos 6:1)
//   waymo   10 Hz        20 s    0.1 / 0.3 / 0.6 (busy junctions) ~ −7.8e3, −6.7e3    0.03                3.0          0.1
//   lyft    10 Hz        25 s    0.5 / 0.3 / 0.2 (suburban)       ~ −660, 1070        0.08                1.0          0.25
#pragma once

#include "core/data/trajectory_pair.h"
#include "core/world/road_builder.h"
#include "core/world/traffic_simulation.h"

#include <array>
#include <string_view>

namespace up::world {

enum class DatasetStyle { kNuplan, kWaymo, kLyft };

DatasetStyle dataset_style_from_name(std::string_view name);  // "nuplan", "waymo", "lyft"; throws otherwise
PairSource pair_source_of(DatasetStyle style);

struct StyleProfile {
  double native_dt = 0.1;                  // s
  double scene_seconds = 10.1;             // recorded length
  std::array<double, 3> layout_weights{};  // straight, 3-way, 4-way
  int min_lanes = 1, max_lanes = 3;
  double speed_limit_low = 11.0, speed_limit_high = 16.7;  // m/s
  double arm_length = 140.0;                               // m of road from the junction outwards (straight roads: 2×)
  double junction_radius_low = 14.0, junction_radius_high = 14.0;  // m, drawn per log
  Vec2 global_offset;                                              // centre of the logs' coordinate range
  double global_offset_spread = 2000.0;                            // m, uniform ± around it per log
  double position_noise = 0.02;                                    // m, σ of the (time-correlated) noise on x, y
  double heading_noise = 0.005;                                    // rad
  // Dataset curation of the pairs: a pair whose history goes straight or stands is kept with this
  // probability, one whose history turns always (Waymo's motion set is mined for interactions;
  // the paper subsamples Lyft), which sets the style's maneuver mix.
  double keep_straight_pairs = 1.0;
  TrafficConfig traffic;  // dt/steps are filled from the rates above
};

StyleProfile style_profile(DatasetStyle style);

}  // namespace up::world
