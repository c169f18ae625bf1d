// `uniplanner train --config FILE [key=value ...]`: the whole pipeline (phases/coordinator.h),
// data-parallel under mpirun. Running it again on the same run_dir resumes; SIGTERM or SIGUSR1
// checkpoints every rank at the next step boundary and exits 0.
#include "dist/communicator.h"
#include "dist/rank_logging.h"
#include "launch/command_registry.h"
#include "phases/config_file.h"
#include "phases/coordinator.h"
#include "phases/stop_signal.h"
#include "phases/uniplanner_pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <iostream>
#include <memory>

namespace up::launch {
namespace {

struct TrainOptions {
  std::string config_path;
  std::vector<std::string> overrides;
  bool list_keys = false;
  bool print_config = false;
};

void list_keys() {
  phases::RunConfig defaults;
  for (const phases::ConfigField& field : phases::config_fields())
    std::cout << field.key << " = " << field.format(defaults) << "    # " << field.description << "\n";
}

int train(const TrainOptions& options) {
  phases::install_stop_signal_handlers();  // first: a SIGUSR1 during start-up must not kill us
  if (options.list_keys) {
    list_keys();
    return 0;
  }
  const phases::RunConfig config = phases::load_run_config(options.config_path, options.overrides);
  if (options.print_config) {
    std::cout << phases::canonical_config_text(config);
    return 0;
  }
  dist::Communicator comm;
  dist::configure_rank_logging(comm, spdlog::level::from_str(config.logging.level));
  const auto started = std::chrono::steady_clock::now();
  if (comm.is_root()) spdlog::info("uniplanner train on {} rank(s), run_dir {}", comm.size(), config.run_dir);
  phases::UniPlannerPipeline pipeline;
  const phases::RunReport report = phases::run_pipeline(config, pipeline, comm);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!comm.is_root()) return 0;
  if (!report.finished) {
    spdlog::warn("stopped after {:.1f} s; run the same command again to resume from the checkpoint", seconds);
    return 0;
  }
  std::cout << "\nResults (" << config.run_dir << ", " << comm.size() << " rank(s), " << seconds << " s)\n"
            << phases::results_table(report) << "final checkpoint: " << report.final_checkpoint << "\n";
  return 0;
}

CommandRegistrar registrar(
    "train", "Train UniPlanner: GFTM, main network, dictionary, HFTDN (resumes a run_dir)", [](CLI::App& app) {
      auto options = std::make_shared<TrainOptions>();
      app.add_option("--config", options->config_path, "YAML configuration (launch/configs/*.yaml)");
      app.add_option("overrides", options->overrides, "key=value overrides applied after the file, e.g. main.lr=1e-4");
      app.add_flag("--list-keys", options->list_keys, "print every configuration key with its default and exit");
      app.add_flag("--print-config", options->print_config, "print the resolved configuration and exit");
      return CommandRunner([options] { return train(*options); });
    });

}  // namespace
}  // namespace up::launch
