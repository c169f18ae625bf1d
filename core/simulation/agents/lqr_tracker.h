// nuPlan's LQRTracker (ref/baselines.md §3.4; nuplan-devkit controller/tracker/lqr.py): from the plan's
// poses it fits a speed and curvature profile by regularised least squares, then computes a
// longitudinal acceleration (one-step LQR towards the speed 1 s ahead) and a steering rate
// (lateral LQR composed over the 10-step horizon on [lateral error, heading error, steering]).
#pragma once

#include "core/simulation/agents/kinematic_bicycle.h"
#include "core/simulation/scenario/trajectory.h"

#include <vector>

namespace up::sim {

struct LqrConfig {
  double q_longitudinal = 10.0;
  double r_longitudinal = 1.0;
  double q_lateral_error = 1.0;
  double q_heading_error = 10.0;
  double q_steering = 0.0;
  double r_lateral = 1.0;
  double dt = 0.1;
  int horizon = 10;  // steps (1 s look-ahead)
  double jerk_penalty = 1e-4;
  double curvature_rate_penalty = 1e-2;
  double stopping_gain = 0.5;
  double stopping_velocity = 0.2;
};

// Speed and curvature profiles fitted to poses spaced dt apart (tracker_utils.py).
struct FittedProfiles {
  std::vector<double> velocity;   // (N - 1,) speed over each displacement
  std::vector<double> curvature;  // (N - 1,)
};
FittedProfiles fit_velocity_and_curvature(const std::vector<Pose>& poses, double dt, double jerk_penalty,
                                          double curvature_rate_penalty);

// The command towards `reference` (the plan's pose now), the speed `reference_velocity` 1 s ahead
// and the curvature profile over the next horizon steps (shorter profiles repeat their last value).
ControlCommand lqr_command(const EgoState& state, const Pose& reference, double reference_velocity,
                           const std::vector<double>& curvature, const VehicleParameters& vehicle,
                           const LqrConfig& config);

// The command that tracks `plan` (poses[0] = now) from `state`.
ControlCommand lqr_track(const EgoState& state, const PlannedTrajectory& plan, const VehicleParameters& vehicle,
                         const LqrConfig& config = {});

}  // namespace up::sim
