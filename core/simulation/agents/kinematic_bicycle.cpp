#include "core/simulation/agents/kinematic_bicycle.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>

namespace up::sim {

EgoState propagate_bicycle(const EgoState& state, const ControlCommand& command, double dt,
                           const VehicleParameters& vehicle, const BicycleConfig& config) {
  // Actuator lags: a' = a + dt/(dt + tau_a) (a_cmd - a); delta' = delta + dt/(dt + tau_d) (delta_ideal - delta).
  const double acceleration =
      state.acceleration + dt / (dt + config.acceleration_time_constant) * (command.acceleration - state.acceleration);
  const double ideal_steering = state.steering_angle + dt * command.steering_rate;
  const double steering =
      state.steering_angle + dt / (dt + config.steering_angle_time_constant) * (ideal_steering - state.steering_angle);

  // Kinematics with the old speed and steering angle.
  EgoState next;
  const double yaw_rate = state.velocity * std::tan(state.steering_angle) / vehicle.wheel_base;
  next.rear_axle.x = state.rear_axle.x + dt * state.velocity * std::cos(state.rear_axle.heading);
  next.rear_axle.y = state.rear_axle.y + dt * state.velocity * std::sin(state.rear_axle.heading);
  next.rear_axle.heading = wrap_angle(state.rear_axle.heading + dt * yaw_rate);
  next.velocity = state.velocity + dt * acceleration;
  next.acceleration = acceleration;
  next.steering_angle = std::clamp(steering, -config.max_steering_angle, config.max_steering_angle);
  next.steering_rate = (next.steering_angle - state.steering_angle) / dt;
  next.yaw_rate = next.velocity * std::tan(next.steering_angle) / vehicle.wheel_base;
  return next;
}

}  // namespace up::sim
