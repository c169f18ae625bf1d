// nuPlan's map-based closed-loop metrics (ref/gameformer.md §6.2-6.3): drivable_area_compliance,
// driving_direction_compliance, ego_progress_along_expert_route, ego_is_making_progress and
// speed_limit_compliance. Each takes the simulated frames (frames[0] = t0).
#pragma once

#include "core/simulation/scenario/simulation_log.h"

namespace up::sim {

struct MapMetricConfig {
  double drivable_area_violation = 0.3;  // m a corner may stray from the drivable area
  double direction_window = 1.0;         // s of progress summed per frame
  double direction_compliant = 2.0;      // m of backward progress: below gives 1
  double direction_violation = 6.0;      // m: below gives 0.5, above 0
  double progress_threshold = 2.0;       // m (score_progress_threshold)
  double min_progress_ratio = 0.2;       // ego_is_making_progress
  double max_overspeed = 2.23;           // m/s (max_overspeed_value_threshold)
};

// Largest distance of any ego corner from the drivable area over the run.
double max_drivable_area_violation(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle);
double drivable_area_score(double max_violation, const MapMetricConfig& config = {});

// Largest backward progress (m, >= 0) along the occupied lane's baseline within any 1 s window.
double max_backward_progress(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle, double dt,
                             const MapMetricConfig& config = {});
double driving_direction_score(double max_backward, const MapMetricConfig& config = {});

// Progress of the ego centre along the expert route, and its ratio to the expert's own.
struct RouteProgress {
  double ego = 0.0;     // m
  double expert = 0.0;  // m
  double ratio = 1.0;   // ego_progress_along_expert_route
};
RouteProgress progress_along_route(const SimulationLog& log, const Scenario& scenario, const VehicleParameters& vehicle,
                                   const MapMetricConfig& config = {});
double making_progress_score(const RouteProgress& progress, const MapMetricConfig& config = {});

// max(0, 1 - sum_t overspeed_t * dt / (max_overspeed * duration)).
double speed_limit_score(const SimulationLog& log, const RoadMap& map, const VehicleParameters& vehicle, double dt,
                         const MapMetricConfig& config = {});

}  // namespace up::sim
