#include "core/simulation/metrics/map_metrics.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace up::sim {

double max_drivable_area_violation(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle) {
  double worst = 0.0;
  for (const SimulationFrame& frame : log.frames)
    for (const Vec2& corner : ego_box(frame.ego.rear_axle, vehicle).corners())
      worst = std::max(worst, map.distance_to_drivable_area(corner));
  return worst;
}

double drivable_area_score(double max_violation, const MapMetricConfig& config) {
  return max_violation < config.drivable_area_violation ? 1.0 : 0.0;
}

double max_backward_progress(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle, double dt,
                             const MapMetricConfig& config) {
  // progress[k]: displacement from frame k-1 to k along the baseline of the lane holding the centre at k.
  std::vector<double> progress(log.frames.size(), 0.0);
  for (size_t k = 1; k < log.frames.size(); ++k) {
    const Pose now = center_pose(log.frames[k].ego.rear_axle, vehicle);
    const Pose before = center_pose(log.frames[k - 1].ego.rear_axle, vehicle);
    const std::optional<int> lane = map.best_lane(now.position(), now.heading);
    if (!lane) continue;
    const Polyline& baseline = map.lane(*lane).baseline;
    progress[k] = baseline.project(now.position()).s - baseline.project(before.position()).s;
  }
  const size_t window = std::max<size_t>(1, static_cast<size_t>(std::lround(config.direction_window / dt)));
  double worst = 0.0, sum = 0.0;
  for (size_t k = 0; k < progress.size(); ++k) {
    sum += progress[k];
    if (k >= window) sum -= progress[k - window];
    worst = std::max(worst, -sum);
  }
  return worst;
}

double driving_direction_score(double max_backward, const MapMetricConfig& config) {
  if (max_backward < config.direction_compliant) return 1.0;
  if (max_backward < config.direction_violation) return 0.5;
  return 0.0;
}

RouteProgress progress_along_route(const SimulationLog& log, const Scenario& scenario, const VehicleParameters& vehicle,
                                   const MapMetricConfig& config) {
  const Polyline route = route_path(scenario);
  const auto s_of = [&](const Pose& rear_axle) { return route.project(center_pose(rear_axle, vehicle).position()).s; };
  RouteProgress p;
  p.ego = s_of(log.frames.back().ego.rear_axle) - s_of(log.frames.front().ego.rear_axle);
  const int first = scenario.start_frame();
  const int last = std::min(scenario.end_frame(), first + static_cast<int>(log.frames.size()) - 1);
  p.expert = s_of(scenario.expert[static_cast<size_t>(last)].rear_axle) -
             s_of(scenario.expert[static_cast<size_t>(first)].rear_axle);
  const double threshold = config.progress_threshold;
  if (p.ego < -threshold) p.ratio = 0.0;
  else p.ratio = std::min(1.0, std::max(p.ego, threshold) / std::max(p.expert, threshold));
  return p;
}

double making_progress_score(const RouteProgress& progress, const MapMetricConfig& config) {
  return progress.ratio >= config.min_progress_ratio ? 1.0 : 0.0;
}

double speed_limit_score(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle, double dt,
                         const MapMetricConfig& config) {
  double overspeed_integral = 0.0;
  for (const SimulationFrame& frame : log.frames) {
    const Pose center = center_pose(frame.ego.rear_axle, vehicle);
    const std::optional<int> lane = map.best_lane(center.position(), center.heading);
    if (!lane) continue;
    overspeed_integral += std::max(0.0, std::abs(frame.ego.velocity) - map.lane(*lane).speed_limit) * dt;
  }
  if (overspeed_integral <= 0.0) return 1.0;
  const double duration = dt * static_cast<double>(log.frames.size() - 1);
  return std::max(0.0, 1.0 - overspeed_integral / (config.max_overspeed * duration));
}

}  // namespace up::sim
