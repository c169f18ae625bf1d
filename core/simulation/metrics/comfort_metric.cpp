#include "core/simulation/metrics/comfort_metric.h"

#include "core/geometry/angle.h"
#include "core/simulation/metrics/savitzky_golay.h"

#include <cmath>
#include <string>

namespace up::sim {

ComfortSignals comfort_signals(const SimulationLog& log, const VehicleParameters& vehicle, double dt) {
  const size_t n = log.frames.size();
  const double d = vehicle.rear_axle_to_center();
  std::vector<double> heading(n), yaw_rate(n), lon(n), lat(n), magnitude(n);
  double unwrapped = log.frames.front().ego.rear_axle.heading;
  for (size_t k = 0; k < n; ++k) {
    if (k > 0) unwrapped += wrap_angle(log.frames[k].ego.rear_axle.heading - log.frames[k - 1].ego.rear_axle.heading);
    heading[k] = unwrapped;
    yaw_rate[k] = log.frames[k].ego.yaw_rate;
  }
  for (size_t k = 0; k < n; ++k) {
    const double yaw_accel = n > 1 ? (yaw_rate[k == 0 ? 1 : k] - yaw_rate[k == 0 ? 0 : k - 1]) / dt : 0.0;
    lon[k] = log.frames[k].ego.acceleration - d * yaw_rate[k] * yaw_rate[k];
    lat[k] = d * yaw_accel;
    magnitude[k] = std::hypot(lon[k], lat[k]);
  }
  ComfortSignals s;
  s.longitudinal_acceleration = savitzky_golay(lon, 8, 2, 0, dt);
  s.lateral_acceleration = savitzky_golay(lat, 8, 2, 0, dt);
  s.jerk = savitzky_golay(savitzky_golay(magnitude, 8, 2, 0, dt), 15, 2, 1, dt);
  s.longitudinal_jerk = savitzky_golay(s.longitudinal_acceleration, 15, 2, 1, dt);
  s.yaw_rate = savitzky_golay(heading, 5, 2, 1, dt);
  s.yaw_acceleration = savitzky_golay(heading, 5, 3, 2, dt);
  return s;
}

std::string first_comfort_violation(const ComfortSignals& s, const ComfortBounds& b) {
  for (size_t k = 0; k < s.yaw_rate.size(); ++k) {
    if (!(std::abs(s.jerk[k]) < b.max_abs_jerk)) return "jerk";
    if (!(std::abs(s.lateral_acceleration[k]) < b.max_abs_lateral_acceleration)) return "lateral_acceleration";
    if (!(s.longitudinal_acceleration[k] > b.min_longitudinal_acceleration &&
          s.longitudinal_acceleration[k] < b.max_longitudinal_acceleration))
      return "longitudinal_acceleration";
    if (!(std::abs(s.longitudinal_jerk[k]) < b.max_abs_longitudinal_jerk)) return "longitudinal_jerk";
    if (!(std::abs(s.yaw_acceleration[k]) < b.max_abs_yaw_acceleration)) return "yaw_acceleration";
    if (!(std::abs(s.yaw_rate[k]) < b.max_abs_yaw_rate)) return "yaw_rate";
  }
  return "";
}

double comfort_score(const ComfortSignals& signals, const ComfortBounds& bounds) {
  return first_comfort_violation(signals, bounds).empty() ? 1.0 : 0.0;
}

}  // namespace up::sim
