// `uniplanner ablate --config FILE [key=value ...]`: the paper's ablation (Tables 4-5). Trains the
// four main networks and their HFTDN under run_dir (phases/ablation.h), simulates the eight
// GFTM / S2D / HFTDN rows on synth-random and synth-hard with log-replayed and IDM agents, and
// prints NR-CLS and R-CLS in the paper's layout; writes OUTPUT/ablation.md and .csv.
#include "dist/agreed_step.h"
#include "dist/communicator.h"
#include "dist/rank_logging.h"
#include "launch/command_registry.h"
#include "phases/ablation.h"
#include "phases/config_file.h"
#include "phases/stop_signal.h"
#include "phases/uniplanner_pipeline.h"
#include "storage/atomic_file.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

namespace up::launch {
namespace {

struct AblateOptions {
  std::string config_path;
  std::vector<std::string> overrides;
  std::string output;  // default RUN_DIR/ablation
  phases::SplitOptions split{
      .name = "", .per_type = 1, .hard_candidates_per_type = 2, .seed = 2026, .types = {}, .cache_dir = {}};
};

int ablate(const AblateOptions& options) {
  phases::install_stop_signal_handlers();
  const phases::RunConfig config = phases::load_run_config(options.config_path, options.overrides);
  dist::Communicator comm;
  dist::configure_rank_logging(comm, spdlog::level::from_str(config.logging.level));
  const auto started = std::chrono::steady_clock::now();
  phases::UniPlannerPipeline pipeline;
  const std::filesystem::path out_dir(options.output.empty() ? config.run_dir + "/ablation" : options.output);
  phases::SplitOptions split = options.split;
  split.cache_dir = out_dir.string();
  const phases::AblationResult result = phases::run_ablation(config, split, pipeline, comm);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!result.finished) {
    if (comm.is_root()) spdlog::warn("stopped after {:.1f} s; run the same command again to resume", seconds);
    return 0;
  }
  dist::run_on_root_agreed(comm, "writing the ablation tables", [&] {
    std::filesystem::create_directories(out_dir);
    const std::string markdown = phases::ablation_markdown(result);
    storage::write_file_atomically(out_dir / "ablation.md", markdown);
    storage::write_file_atomically(out_dir / "ablation.csv", phases::ablation_csv(result));
    std::cout << "\n"
              << markdown << "\n(" << comm.size() << " rank(s), " << seconds << " s; wrote "
              << (out_dir / "ablation.md").string() << " and ablation.csv)\n";
  });
  return 0;
}

CommandRegistrar registrar(
    "ablate", "The paper's GFTM/S2D/HFTDN ablation (Tables 4-5): train, simulate, tabulate", [](CLI::App& app) {
      auto options = std::make_shared<AblateOptions>();
      app.add_option("--config", options->config_path, "YAML configuration (launch/configs/*.yaml)")->required();
      app.add_option("overrides", options->overrides, "key=value overrides applied after the file");
      app.add_option("--per-type", options->split.per_type, "scenarios per type in each split")->capture_default_str();
      app.add_option("--hard-candidates", options->split.hard_candidates_per_type,
                     "synth-hard: PDM-Closed candidates per type")
          ->capture_default_str();
      app.add_option("--seed", options->split.seed, "split seed")->capture_default_str();
      app.add_option("--types", options->split.types, "only these scenario types (comma-separated; default all)")
          ->delimiter(',');
      app.add_option("--output", options->output, "directory for ablation.md / .csv (default RUN_DIR/ablation)");
      return CommandRunner([options] { return ablate(*options); });
    });

}  // namespace
}  // namespace up::launch
