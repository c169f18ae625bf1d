// `uniplanner simulate`: closed-loop evaluation of a planner on a synthetic split, printing and
// writing the per-type and overall NR-CLS (non-reactive agents) or R-CLS (reactive IDM agents).
// Under mpirun the scenarios are spread over the ranks; rank 0 prints and writes.
#include "dist/agreed_step.h"
#include "launch/command_registry.h"
#include "phases/closed_loop_evaluation.h"
#include "phases/closed_loop_learned_planner.h"
#include "storage/atomic_file.h"

#include <filesystem>
#include <iostream>

namespace up::launch {
namespace {

struct SimulateArgs {
  std::string planner = "idm";
  std::string checkpoint;
  std::string dictionary;
  std::string agents = "non-reactive";
  std::string output = "runs/simulate";
  bool render = false;
  phases::SplitOptions split;
};

// The planner factory of --planner; loads the checkpoint once (every scenario shares the network).
phases::PlannerFactory planner_factory(const SimulateArgs& args) {
  if (const std::optional<phases::LearnedPlannerKind> kind = phases::learned_planner_kind(args.planner)) {
    if (args.checkpoint.empty()) throw std::invalid_argument("--planner " + args.planner + " needs --checkpoint CKPT");
    auto loaded = std::make_shared<phases::LoadedLearnedPlanner>(args.checkpoint, args.dictionary);
    return [loaded, kind] { return loaded->make_planner(*kind); };
  }
  if (!args.checkpoint.empty() || !args.dictionary.empty())
    throw std::invalid_argument("--checkpoint and --dictionary are only for --planner uniplanner or uniplanner_raw; " +
                                args.planner + " takes none");
  sim::make_rule_based_planner(args.planner);  // fail fast on an unknown name
  return [name = args.planner] { return sim::make_rule_based_planner(name); };
}

int run_simulate(const SimulateArgs& args) {
  const phases::PlannerFactory make_planner = planner_factory(args);
  dist::Communicator comm;
  sim::SimulationConfig config;
  config.agents = sim::parse_agent_mode(args.agents);
  phases::SplitOptions split_options = args.split;
  split_options.cache_dir = args.output;
  const std::vector<phases::ScenarioSpec> split = phases::build_split(split_options, comm);
  const std::string stem = args.planner + "_" + args.split.name + "_" + args.agents;
  const std::filesystem::path out_dir(args.output);
  const std::string render_dir = args.render ? (out_dir / (stem + "_svg")).string() : "";
  const phases::ClosedLoopResult result = phases::run_closed_loop(split, make_planner, config, comm, render_dir);
  dist::run_on_root_agreed(comm, "writing the scores", [&] {
    const std::string column = config.agents == sim::AgentMode::kReactive ? "R-CLS" : "NR-CLS";
    const sim::ScoreTable table = sim::aggregate_scores(result.metrics);
    const std::string markdown = phases::score_table_markdown(table, column);
    const double speed = result.simulated_seconds / result.wall_seconds / result.ranks;
    std::cout << "# " << args.planner << " on " << args.split.name << ", " << args.agents << " agents\n\n"
              << markdown << "\nsimulated " << result.simulated_seconds << " scenario-s in " << result.wall_seconds
              << " s wall on " << result.ranks << " rank(s): " << speed << " scenario-s per wall-s per core\n";
    const std::string fallbacks = phases::fallback_table_markdown(result.metrics);
    if (!fallbacks.empty()) std::cout << "\nplanning steps that fell back to the raw network plan\n\n" << fallbacks;
    std::filesystem::create_directories(out_dir);
    storage::write_file_atomically(out_dir / (stem + ".md"), markdown);
    storage::write_file_atomically(out_dir / (stem + ".csv"), phases::score_table_csv(table, column));
    storage::write_file_atomically(out_dir / (stem + "_scenarios.csv"), phases::scenario_metrics_csv(result.metrics));
    std::cout << "wrote " << (out_dir / (stem + ".md")).string() << ", .csv and _scenarios.csv"
              << (args.render ? ", pictures in " + render_dir : "") << "\n";
  });
  return 0;
}

CommandRegistrar registrar(
    "simulate", "Closed-loop evaluation (nuPlan NR-CLS / R-CLS) on a synthetic split", [](CLI::App& app) {
      auto args = std::make_shared<SimulateArgs>();
      app.add_option("--planner", args->planner,
                     "log_replay | idm | pdm_closed | uniplanner (the network with the planning stack) | "
                     "uniplanner_raw (its bare plan)")
          ->capture_default_str();
      app.add_option(
          "--checkpoint", args->checkpoint,
          "uniplanner, uniplanner_raw: a trainer checkpoint (RUN_DIR/final.ckpt, a main or hftdn checkpoint)");
      app.add_option("--dictionary", args->dictionary,
                     "uniplanner with HFTDN: the dictionary file (default: the checkpoint's RUN_DIR/dictionary.bin)");
      app.add_option("--split", args->split.name, "synth-random | synth-hard")->capture_default_str();
      app.add_option("--agents", args->agents, "non-reactive (log replay) | reactive (IDM)")->capture_default_str();
      app.add_option("--per-type", args->split.per_type, "scenarios per type")->capture_default_str();
      app.add_option("--hard-candidates", args->split.hard_candidates_per_type,
                     "synth-hard: PDM-Closed candidates per type")
          ->capture_default_str();
      app.add_option("--types", args->split.types, "only these scenario types (comma-separated; default all)")
          ->delimiter(',');
      app.add_option("--seed", args->split.seed, "split seed")->capture_default_str();
      app.add_option("--output", args->output, "directory for the tables")->capture_default_str();
      app.add_flag("--render", args->render, "write one SVG per scenario (map, agents, executed path, plans)");
      return CommandRunner([args] { return run_simulate(*args); });
    });

}  // namespace
}  // namespace up::launch
