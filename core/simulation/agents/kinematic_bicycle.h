// nuPlan's KinematicBicycleModel (ref/baselines.md §3.4): first-order lags on acceleration and
// steering angle, then a forward-Euler step of the rear-axle bicycle.
#pragma once

#include "core/simulation/scenario/vehicle.h"

namespace up::sim {

struct BicycleConfig {
  double max_steering_angle = 1.0471975511965976;  // pi / 3
  double acceleration_time_constant = 0.2;         // s
  double steering_angle_time_constant = 0.05;      // s
};

struct ControlCommand {
  double acceleration = 0.0;   // m/s^2, longitudinal
  double steering_rate = 0.0;  // rad/s
};

// One step of length dt from `state` under `command`.
EgoState propagate_bicycle(const EgoState& state, const ControlCommand& command, double dt,
                           const VehicleParameters& vehicle, const BicycleConfig& config = {});

}  // namespace up::sim
