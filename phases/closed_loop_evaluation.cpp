#include "phases/closed_loop_evaluation.h"

#include "core/simulation/scenario/scenario_catalog.h"
#include "core/simulation/svg_render.h"
#include "core/tensor/random.h"
#include "dist/agreed_step.h"
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace up::phases {
namespace {

// `per_type` seeded scenarios of each type in `only` (every type when empty).
std::vector<ScenarioSpec> sample_specs(int per_type, uint64_t seed, const std::vector<std::string>& only) {
  const auto& types = sim::scenario_types();
  for (const std::string& type : only)
    if (std::find(types.begin(), types.end(), type) == types.end())
      throw std::invalid_argument("split: unknown scenario type '" + type + "'");
  std::vector<ScenarioSpec> specs;
  for (size_t t = 0; t < types.size(); ++t) {
    if (!only.empty() && std::find(only.begin(), only.end(), types[t]) == only.end()) continue;
    for (int i = 0; i < per_type; ++i) specs.push_back({types[t], sim::sample_seed(seed, t, i)});
  }
  return specs;
}

std::vector<ScenarioSpec> read_split_file(const std::string& path) {
  std::istringstream in(storage::read_file_text(path));
  std::vector<ScenarioSpec> specs;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    ScenarioSpec spec;
    if (!(fields >> spec.type >> spec.seed))
      throw std::runtime_error(path + ": line " + std::to_string(number) + " is not 'type seed': '" + line + "'");
    specs.push_back(spec);
  }
  if (specs.empty()) throw std::runtime_error(path + ": no scenarios (delete the file to choose the split again)");
  return specs;
}

void write_split_file(const std::string& path, const std::vector<ScenarioSpec>& specs) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::string text;
  for (const ScenarioSpec& spec : specs) text += spec.type + ' ' + std::to_string(spec.seed) + '\n';
  storage::write_file_atomically(path, text);
}

// synth-hard's candidates: `hard_candidates_per_type` per type from the split seed's hard stream.
std::vector<ScenarioSpec> hard_candidate_specs(const SplitOptions& options) {
  return sample_specs(options.hard_candidates_per_type, splitmix64(options.seed ^ 0x4841524455ull), options.types);
}

// The metrics of one scenario packed as doubles, for the cross-rank sum.
constexpr size_t kPacked = 13;
void pack(const sim::ScenarioMetrics& m, double failed, double* out) {
  const double values[kPacked] = {m.no_at_fault_collisions,
                                  m.drivable_area_compliance,
                                  m.making_progress,
                                  m.driving_direction_compliance,
                                  m.progress_along_route,
                                  m.ttc_within_bound,
                                  m.speed_limit_compliance,
                                  m.comfortable,
                                  m.score,
                                  failed,
                                  1.0,
                                  static_cast<double>(m.planning_steps),
                                  static_cast<double>(m.fallback_steps)};
  std::copy(values, values + kPacked, out);
}
sim::ScenarioMetrics unpack(const double* in) {
  sim::ScenarioMetrics m;
  m.no_at_fault_collisions = in[0];
  m.drivable_area_compliance = in[1];
  m.making_progress = in[2];
  m.driving_direction_compliance = in[3];
  m.progress_along_route = in[4];
  m.ttc_within_bound = in[5];
  m.speed_limit_compliance = in[6];
  m.comfortable = in[7];
  m.score = in[8];
  if (in[9] > 0.0) m.error = "planner failed (see the log of the rank that ran it)";
  m.planning_steps = static_cast<int>(in[11]);
  m.fallback_steps = static_cast<int>(in[12]);
  return m;
}

// "off_route at steps 3-14, 20; no_predictions at step 40": each reason with its steps, runs joined.
std::string fallback_summary(const std::vector<sim::PlannerFallback>& fallbacks) {
  std::map<std::string, std::vector<int>> steps;
  for (const sim::PlannerFallback& f : fallbacks) steps[f.reason].push_back(f.step);
  std::string out;
  for (const auto& [reason, list] : steps) {
    out += (out.empty() ? "" : "; ") + reason + " at step" + (list.size() > 1 ? "s " : " ");
    for (size_t i = 0; i < list.size();) {
      size_t j = i;
      while (j + 1 < list.size() && list[j + 1] == list[j] + 1) ++j;
      out += (i == 0 ? "" : ", ") + std::to_string(list[i]) + (j > i ? "-" + std::to_string(list[j]) : "");
      i = j + 1;
    }
  }
  return out;
}

// The planner's fallbacks of the scenario just run: logged (scenario, steps, reasons) and counted.
void record_fallbacks(const sim::Planner& planner, const sim::Scenario& scenario, sim::ScenarioMetrics& metrics) {
  const sim::PlannerFallbacks report = planner.fallbacks();
  metrics.planning_steps = report.planning_steps;
  metrics.fallback_steps = static_cast<int>(report.fallbacks.size());
  if (!report.fallbacks.empty())
    spdlog::warn("{}: {} of {} planning steps fell back to the raw plan: {}", scenario.name, report.fallbacks.size(),
                 report.planning_steps, fallback_summary(report.fallbacks));
}

sim::ScenarioMetrics run_one(const sim::Scenario& scenario, sim::Planner& planner, const sim::SimulationConfig& config,
                             const std::string& render_dir) {
  try {
    sim::SimulationConfig local = config;
    local.keep_plans = local.keep_plans || !render_dir.empty();
    const sim::SimulationLog log = sim::simulate_scenario(scenario, planner, local);
    if (!render_dir.empty()) {
      storage::write_file_atomically(
          std::filesystem::path(render_dir) / (scenario.name + ".svg"),
          sim::render_svg(scenario,
                          {{&log, "#d62728", planner.name() + " (" + sim::agent_mode_name(config.agents) + ")"}},
                          config.vehicle));
    }
    sim::ScenarioMetrics metrics = sim::evaluate_closed_loop(log, scenario, config.vehicle);
    record_fallbacks(planner, scenario, metrics);
    return metrics;
  } catch (const sim::ScenarioError& e) {
    spdlog::error("{}", e.what());
    sim::ScenarioMetrics failed;
    failed.scenario = scenario.name;
    failed.type = scenario.type;
    failed.error = e.what();
    failed.score = 0.0;
    record_fallbacks(planner, scenario, failed);
    return failed;
  }
}

}  // namespace

ClosedLoopResult run_closed_loop(const std::vector<ScenarioSpec>& split, const PlannerFactory& make_planner,
                                 const sim::SimulationConfig& config, const dist::Communicator& comm,
                                 const std::string& render_dir) {
  const auto start = std::chrono::steady_clock::now();
  if (!render_dir.empty()) std::filesystem::create_directories(render_dir);
  std::vector<double> packed(split.size() * kPacked, 0.0);  // (scenarios, kPacked), each row filled by one rank
  std::vector<sim::ScenarioMetrics> local(split.size());
  std::unique_ptr<sim::Planner> planner = make_planner();
  double simulated = 0.0;
  for (size_t i = static_cast<size_t>(comm.rank()); i < split.size(); i += static_cast<size_t>(comm.size())) {
    const sim::Scenario scenario = sim::make_scenario(split[i].type, split[i].seed);
    local[i] = run_one(scenario, *planner, config, render_dir);
    pack(local[i], local[i].error.empty() ? 0.0 : 1.0, packed.data() + i * kPacked);
    simulated += scenario.simulation_steps * scenario.dt;
  }
  comm.allreduce(std::span<double>(packed), dist::ReduceOp::kSum);
  ClosedLoopResult result;
  result.ranks = comm.size();
  for (size_t i = 0; i < split.size(); ++i) {
    sim::ScenarioMetrics m = local[i].scenario.empty() ? unpack(packed.data() + i * kPacked) : local[i];
    m.scenario = sim::scenario_name(split[i].type, split[i].seed);
    m.type = split[i].type;
    result.metrics.push_back(std::move(m));
  }
  result.simulated_seconds = comm.allreduce(simulated, dist::ReduceOp::kSum);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.wall_seconds = comm.allreduce(wall, dist::ReduceOp::kMax);
  return result;
}

std::vector<ScenarioSpec> evaluation_candidate_specs(const SplitOptions& options) {
  std::vector<ScenarioSpec> specs = sample_specs(options.per_type, options.seed, options.types);
  const std::vector<ScenarioSpec> hard = hard_candidate_specs(options);
  specs.insert(specs.end(), hard.begin(), hard.end());
  return specs;
}

std::vector<ScenarioSpec> build_split(const SplitOptions& options, const dist::Communicator& comm) {
  if (options.per_type <= 0)
    throw std::invalid_argument("split: per_type must be > 0, got " + std::to_string(options.per_type));
  if (options.name == "synth-random") return sample_specs(options.per_type, options.seed, options.types);
  if (options.name != "synth-hard")
    throw std::invalid_argument("unknown split '" + options.name + "' (known: synth-random, synth-hard)");
  if (options.hard_candidates_per_type < options.per_type)
    throw std::invalid_argument("synth-hard: hard_candidates_per_type (" +
                                std::to_string(options.hard_candidates_per_type) + ") must be >= per_type (" +
                                std::to_string(options.per_type) + ")");
  const std::string cache = hard_split_file(options);
  if (!cache.empty() && std::filesystem::exists(cache)) return read_split_file(cache);
  // Candidates from a seed stream disjoint from synth-random's; PDM-Closed non-reactive scores them.
  const std::vector<ScenarioSpec> candidates = hard_candidate_specs(options);
  const ClosedLoopResult pdm = run_closed_loop(
      candidates, [] { return sim::make_rule_based_planner("pdm_closed"); }, sim::SimulationConfig{}, comm);
  std::vector<ScenarioSpec> hard;
  const size_t per_type = static_cast<size_t>(options.hard_candidates_per_type);
  for (size_t first = 0; first < candidates.size(); first += per_type) {
    std::vector<size_t> order(per_type);
    std::iota(order.begin(), order.end(), first);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return pdm.metrics[a].score < pdm.metrics[b].score; });
    for (int k = 0; k < options.per_type; ++k) hard.push_back(candidates[order[static_cast<size_t>(k)]]);
  }
  if (!cache.empty())
    dist::run_on_root_agreed(comm, "writing the synth-hard split", [&] { write_split_file(cache, hard); });
  return hard;
}

std::string hard_split_file(const SplitOptions& options) {
  if (options.cache_dir.empty()) return "";
  std::string name = "synth-hard_seed" + std::to_string(options.seed) + "_" + std::to_string(options.per_type) + "of" +
                     std::to_string(options.hard_candidates_per_type);
  for (const std::string& type : options.types) name += "_" + type;
  return (std::filesystem::path(options.cache_dir) / (name + ".txt")).string();
}

namespace {

// One row per type then the overall row, each through `row(name, count, score x100, is_overall)`.
template <typename Row>
std::string table_rows(const sim::ScoreTable& table, Row row) {
  std::string out;
  for (const auto& [type, score] : table.type_score) out += row(type, table.type_count.at(type), 100.0 * score, false);
  return out + row("overall", table.count, 100.0 * table.overall, true);
}

std::string formatted(const char* format, const std::string& name, int count, double score) {
  char line[256];
  std::snprintf(line, sizeof line, format, name.c_str(), count, score);
  return line;
}

}  // namespace

std::string score_table_markdown(const sim::ScoreTable& table, const std::string& column) {
  std::string out = "| scenario type | n | " + column + " |\n|---|---:|---:|\n";
  out += table_rows(table, [](const std::string& name, int count, double score, bool overall) {
    return formatted(overall ? "| **%s** | %d | **%.2f** |\n" : "| %s | %d | %.2f |\n", name, count, score);
  });
  if (table.failed > 0) out += "\n" + std::to_string(table.failed) + " scenario(s) failed (planner error, scored 0).\n";
  return out;
}

std::string score_table_csv(const sim::ScoreTable& table, const std::string& column) {
  return "scenario_type,count," + column + "\n" +
         table_rows(table, [](const std::string& name, int count, double score, bool) {
           return formatted("%s,%d,%.4f\n", name, count, score);
         });
}

std::string fallback_table_markdown(const std::vector<sim::ScenarioMetrics>& metrics) {
  std::map<std::string, std::pair<long, long>> by_type;  // type -> (planning steps, fallback steps)
  long steps = 0, fallbacks = 0;
  for (const sim::ScenarioMetrics& m : metrics) {
    by_type[m.type].first += m.planning_steps;
    by_type[m.type].second += m.fallback_steps;
    steps += m.planning_steps;
    fallbacks += m.fallback_steps;
  }
  if (steps == 0) return "";
  const auto row = [](const std::string& name, long n, long fell, bool overall) {
    char line[256];
    const char* format = overall ? "| **%s** | %ld | %ld | **%.1f %%** |\n" : "| %s | %ld | %ld | %.1f %% |\n";
    const double share = n > 0 ? 100.0 * static_cast<double>(fell) / static_cast<double>(n) : 0.0;
    std::snprintf(line, sizeof line, format, name.c_str(), n, fell, share);
    return std::string(line);
  };
  std::string out = "| scenario type | planning steps | fell back | share |\n|---|---:|---:|---:|\n";
  for (const auto& [type, counts] : by_type) out += row(type, counts.first, counts.second, false);
  return out + row("overall", steps, fallbacks, true);
}

std::string scenario_metrics_csv(const std::vector<sim::ScenarioMetrics>& metrics) {
  std::ostringstream out;
  out << "scenario,type,no_ego_at_fault_collisions,drivable_area_compliance,ego_is_making_progress,"
         "driving_direction_compliance,ego_progress_along_expert_route,time_to_collision_within_bound,"
         "speed_limit_compliance,ego_is_comfortable,score,planning_steps,fallback_steps,error\n";
  for (const sim::ScenarioMetrics& m : metrics) {
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.4f,%.3f,%.4f,%d,%d,", m.scenario.c_str(),
                  m.type.c_str(), m.no_at_fault_collisions, m.drivable_area_compliance, m.making_progress,
                  m.driving_direction_compliance, m.progress_along_route, m.ttc_within_bound, m.speed_limit_compliance,
                  m.comfortable, m.score, m.planning_steps, m.fallback_steps);
    std::string error = m.error;
    std::replace(error.begin(), error.end(), ',', ';');
    std::replace(error.begin(), error.end(), '\n', ' ');
    out << line << '"' << error << "\"\n";
  }
  return out.str();
}

}  // namespace up::phases
