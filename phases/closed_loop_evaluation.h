// Closed-loop evaluation runs: build a split (synth-random, synth-hard), simulate every scenario
// with a planner (scenarios spread over the ranks), score them with nuPlan's closed-loop score and
// print/write the per-type and overall table. A scenario whose planner fails (throws, NaN, too
// short a plan) scores 0 with its error recorded, and the run goes on.
#pragma once

#include "core/simulation/metrics/closed_loop_score.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/simulator.h"
#include "dist/communicator.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace up::phases {

struct ScenarioSpec {
  std::string type;
  uint64_t seed = 0;
};

struct SplitOptions {
  std::string name = "synth-random";  // or "synth-hard"
  int per_type = 4;                   // scenarios per type in the split
  int hard_candidates_per_type = 12;  // synth-hard: PDM-Closed runs per type, the lowest per_type kept
  uint64_t seed = 2026;
  std::vector<std::string> types;  // only these scenario types (empty: all); seeds as in the full split
  // synth-hard: when set, the chosen scenarios are read from / written to a file in this directory
  // named by the options (hard_split_file), so the PDM-Closed selection runs once per split.
  std::string cache_dir;
};

// cache_dir/synth-hard_seed<S>_<per_type>of<K>[_<types>].txt: one "type seed" line per scenario.
std::string hard_split_file(const SplitOptions& options);

using PlannerFactory = std::function<std::unique_ptr<sim::Planner>()>;

struct ClosedLoopResult {
  std::vector<sim::ScenarioMetrics> metrics;  // (scenarios,) in split order, on every rank
  double simulated_seconds = 0.0;             // summed over scenarios
  double wall_seconds = 0.0;                  // of the whole run (max over ranks)
  int ranks = 1;
};

// The split's scenarios (types and seeds). synth-hard runs PDM-Closed, non-reactive, on the
// candidates: the same split on every rank and every run with the same seed.
std::vector<ScenarioSpec> build_split(const SplitOptions& options, const dist::Communicator& comm);

// Every scenario a split with these options can contain, without running anything: synth-random's
// sample and all of synth-hard's candidates (options.name is ignored). Training data must avoid them.
std::vector<ScenarioSpec> evaluation_candidate_specs(const SplitOptions& options);

// Simulates and scores every scenario; rank r takes scenarios r, r + size, ...
// When render_dir is non-empty, writes <render_dir>/<scenario>.svg per scenario.
ClosedLoopResult run_closed_loop(const std::vector<ScenarioSpec>& split, const PlannerFactory& make_planner,
                                 const sim::SimulationConfig& config, const dist::Communicator& comm,
                                 const std::string& render_dir = "");

// Per-type and overall table; `column` is the score's name (NR-CLS or R-CLS), scores x100.
std::string score_table_markdown(const sim::ScoreTable& table, const std::string& column);
std::string score_table_csv(const sim::ScoreTable& table, const std::string& column);
// Per type and overall: the planner's planning steps, those that fell back and their share; empty
// when the planner reported no planning steps (a planner without a fallback).
std::string fallback_table_markdown(const std::vector<sim::ScenarioMetrics>& metrics);
// Every metric of every scenario as CSV.
std::string scenario_metrics_csv(const std::vector<sim::ScenarioMetrics>& metrics);

}  // namespace up::phases
