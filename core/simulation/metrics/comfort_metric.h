// nuPlan's ego_is_comfortable (ref/gameformer.md §6.3): six signals from the ego's centre, filtered as
// nuplan-devkit metrics/utils/state_extractors.py does, must stay strictly within bounds at every
// frame. In the bicycle model the rear axle has acceleration (a, 0) in the body frame; the devkit
// shifts it to the centre with a_center = (a - d * w^2, d * alpha), d = rear axle to centre.
#pragma once

#include "core/simulation/scenario/simulation_log.h"

namespace up::sim {

struct ComfortBounds {
  double max_abs_jerk = 8.37;
  double max_abs_lateral_acceleration = 4.89;
  double min_longitudinal_acceleration = -4.05;
  double max_longitudinal_acceleration = 2.40;
  double max_abs_longitudinal_jerk = 4.13;
  double max_abs_yaw_acceleration = 1.93;
  double max_abs_yaw_rate = 0.95;
};

struct ComfortSignals {
  std::vector<double> longitudinal_acceleration, lateral_acceleration, jerk, longitudinal_jerk, yaw_rate,
      yaw_acceleration;  // each (frames,)
};

ComfortSignals comfort_signals(const SimulationLog& log, const VehicleParameters& vehicle, double dt);
// Name of the first bound crossed ("" when comfortable).
std::string first_comfort_violation(const ComfortSignals& signals, const ComfortBounds& bounds = {});
double comfort_score(const ComfortSignals& signals, const ComfortBounds& bounds = {});

}  // namespace up::sim
