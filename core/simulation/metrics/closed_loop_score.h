// nuPlan's closed-loop score (ref/gameformer.md §6.1): per scenario, the product of the four
// multiplier metrics times the weighted mean (5 progress, 5 TTC, 4 speed limit, 2 comfort) / 16;
// per type the mean; overall the mean over all scenarios. Scores here are in [0, 1]; tables show x100.
#pragma once

#include "core/simulation/scenario/simulation_log.h"

#include <map>
#include <string>
#include <vector>

namespace up::sim {

struct ScenarioMetrics {
  std::string scenario;
  std::string type;
  // multipliers
  double no_at_fault_collisions = 1.0;
  double drivable_area_compliance = 1.0;
  double making_progress = 1.0;
  double driving_direction_compliance = 1.0;
  // weighted
  double progress_along_route = 1.0;
  double ttc_within_bound = 1.0;
  double speed_limit_compliance = 1.0;
  double comfortable = 1.0;
  double score = 0.0;
  std::string error;  // non-empty when the run failed (score 0)
  // Reported by the planner (Planner::fallbacks()), not scored: its planning steps and those that
  // fell back (0 and 0 for planners without a fallback).
  int planning_steps = 0;
  int fallback_steps = 0;
};

double closed_loop_scenario_score(const ScenarioMetrics& m);

// Every metric of one finished run.
ScenarioMetrics evaluate_closed_loop(const SimulationLog& log, const Scenario& scenario,
                                     const VehicleParameters& vehicle);

struct ScoreTable {
  std::map<std::string, double> type_score;  // type -> mean score
  std::map<std::string, int> type_count;
  double overall = 0.0;
  int count = 0;
  int failed = 0;
};
ScoreTable aggregate_scores(const std::vector<ScenarioMetrics>& metrics);

}  // namespace up::sim
