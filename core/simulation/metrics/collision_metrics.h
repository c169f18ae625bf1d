// nuPlan's no_ego_at_fault_collisions and time_to_collision_within_bound (ref/gameformer.md §6.2-6.3;
// nuplan-devkit metrics/evaluation_metrics/common/no_ego_at_fault_collisions.py,
// time_to_collision_within_bound.py, metrics/utils/collision_utils.py).
#pragma once

#include "core/simulation/scenario/simulation_log.h"
#include "core/simulation/scenario/vehicle.h"

#include <string>
#include <vector>

namespace up::sim {

enum class CollisionType { kStoppedEgo, kStoppedTrack, kActiveFront, kActiveRear, kActiveLateral };
const char* collision_type_name(CollisionType type);

struct Collision {
  int frame = 0;  // index into SimulationLog::frames
  int track = 0;
  AgentType agent_type = AgentType::kVehicle;
  CollisionType type = CollisionType::kActiveFront;
  bool at_fault = false;
};

struct CollisionConfig {
  double stopped_speed = 0.05;               // m/s: ego or track at or below this counts as stopped
  double behind_angle = 2.6179938779914944;  // 150 deg: a track further round than this is behind
};

// Every first contact between the ego and a track, classified.
std::vector<Collision> find_collisions(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle,
                                       const CollisionConfig& config = {});

// prod over classes of max(0, 1 - n / (threshold + 1)); thresholds vehicle 0, VRU 0, objects 1.
double at_fault_collision_score(const std::vector<Collision>& collisions);

struct TtcConfig {
  double least_min_ttc = 0.95;              // s
  double time_step = 0.1;                   // s
  double horizon = 3.0;                     // s
  double ahead_angle = 0.5235987755982988;  // 30 deg
  double stopped_ego_speed = 5e-3;
};

// Per-frame time to collision (infinity when none within the horizon), constant speed and heading.
std::vector<double> time_to_collision(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle,
                                      const std::vector<Collision>& collisions, const TtcConfig& config = {});
// 1 when every frame's TTC exceeds least_min_ttc, else 0.
double ttc_score(const std::vector<double>& ttc, const TtcConfig& config = {});

}  // namespace up::sim
