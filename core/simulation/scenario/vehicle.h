// The ego vehicle (nuPlan's Pacifica, ref/baselines.md §3.5) and its dynamic state at the rear axle.
#pragma once

#include "core/simulation/scenario/geometry.h"

namespace up::sim {

struct VehicleParameters {
  double width = 2.297;
  double front_length = 4.049;  // rear axle to front bumper
  double rear_length = 1.127;   // rear axle to rear bumper
  double wheel_base = 3.089;
  double length() const { return front_length + rear_length; }
  double rear_axle_to_center() const { return 0.5 * length() - rear_length; }  // 1.461
};

struct EgoState {
  Pose rear_axle;
  double velocity = 0.0;        // longitudinal, rear axle (lateral is 0 in the bicycle model)
  double acceleration = 0.0;    // longitudinal
  double steering_angle = 0.0;  // tire steering angle
  double steering_rate = 0.0;
  double yaw_rate = 0.0;
};

Pose center_pose(const Pose& rear_axle, const VehicleParameters& vehicle);
Pose rear_axle_pose(const Pose& center, const VehicleParameters& vehicle);
OrientedBox ego_box(const Pose& rear_axle, const VehicleParameters& vehicle);

}  // namespace up::sim
