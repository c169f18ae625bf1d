#include "core/simulation/metrics/closed_loop_score.h"

#include "core/simulation/metrics/collision_metrics.h"
#include "core/simulation/metrics/comfort_metric.h"
#include "core/simulation/metrics/map_metrics.h"

namespace up::sim {

double closed_loop_scenario_score(const ScenarioMetrics& m) {
  const double multiplier =
      m.no_at_fault_collisions * m.drivable_area_compliance * m.making_progress * m.driving_direction_compliance;
  const double weighted =
      (5.0 * m.progress_along_route + 5.0 * m.ttc_within_bound + 4.0 * m.speed_limit_compliance + 2.0 * m.comfortable) /
      16.0;
  return multiplier * weighted;
}

ScenarioMetrics evaluate_closed_loop(const SimulationLog& log, const Scenario& scenario,
                                     const VehicleParameters& vehicle) {
  ScenarioMetrics m;
  m.scenario = scenario.name;
  m.type = scenario.type;
  const std::vector<Collision> collisions = find_collisions(log, scenario.map, vehicle);
  m.no_at_fault_collisions = at_fault_collision_score(collisions);
  m.drivable_area_compliance = drivable_area_score(max_drivable_area_violation(log, scenario.map, vehicle));
  m.driving_direction_compliance =
      driving_direction_score(max_backward_progress(log, scenario.map, vehicle, scenario.dt));
  const RouteProgress progress = progress_along_route(log, scenario, vehicle);
  m.progress_along_route = progress.ratio;
  m.making_progress = making_progress_score(progress);
  m.ttc_within_bound = ttc_score(time_to_collision(log, scenario.map, vehicle, collisions));
  m.speed_limit_compliance = speed_limit_score(log, scenario.map, vehicle, scenario.dt);
  m.comfortable = comfort_score(comfort_signals(log, vehicle, scenario.dt));
  m.score = closed_loop_scenario_score(m);
  return m;
}

ScoreTable aggregate_scores(const std::vector<ScenarioMetrics>& metrics) {
  ScoreTable table;
  for (const ScenarioMetrics& m : metrics) {
    table.type_score[m.type] += m.score;
    ++table.type_count[m.type];
    table.overall += m.score;
    ++table.count;
    if (!m.error.empty()) ++table.failed;
  }
  for (auto& [type, sum] : table.type_score) sum /= table.type_count[type];
  if (table.count > 0) table.overall /= table.count;
  return table;
}

}  // namespace up::sim
