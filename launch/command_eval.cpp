// `uniplanner eval --checkpoint CKPT [--data DIR] [--csv FILE] [key=value ...]`: open-loop
// ADE/FDE/AHE/FHE and predictor minADE/minFDE of a trained checkpoint on held-out scenes
// (phases/checkpoint_evaluation.h). Under mpirun the scenes are split over the ranks.
#include "dist/agreed_step.h"
#include "dist/communicator.h"
#include "dist/rank_logging.h"
#include "launch/command_registry.h"
#include "phases/checkpoint_evaluation.h"
#include "storage/atomic_file.h"

#include <filesystem>
#include <iostream>
#include <memory>

namespace up::launch {
namespace {

struct EvalOptions {
  phases::CheckpointEvaluationRequest request;
  std::string csv;
};

int evaluate(const EvalOptions& options) {
  dist::Communicator comm;
  dist::configure_rank_logging(comm, spdlog::level::info);
  const phases::CheckpointEvaluation evaluation = phases::evaluate_checkpoint(options.request, comm);
  dist::run_on_root_agreed(comm, "writing the evaluation", [&] {
    const std::filesystem::path checkpoint(options.request.checkpoint);
    const std::string csv = options.csv.empty() ? (checkpoint.parent_path() / "eval.csv").string() : options.csv;
    storage::write_file_atomically(csv, phases::evaluation_csv(evaluation));
    std::cout << "Open-loop evaluation of " << options.request.checkpoint << " on " << evaluation.scene_directory
              << " (" << comm.size() << " rank(s))\n"
              << phases::evaluation_table(evaluation) << "csv: " << csv << "\n";
  });
  return 0;
}

CommandRegistrar registrar(
    "eval", "Open-loop metrics of a checkpoint on held-out scenes (ADE, FDE, AHE, FHE, minADE, minFDE)",
    [](CLI::App& app) {
      auto options = std::make_shared<EvalOptions>();
      app.add_option("--checkpoint", options->request.checkpoint, "a main or hftdn checkpoint, e.g. RUN_DIR/final.ckpt")
          ->required();
      app.add_option("--data", options->request.data,
                     "scene directory (DIR/scenes/heldout if present); default: the stored data.dir");
      app.add_option("--dictionary", options->request.dictionary,
                     "trajectory dictionary for HFTDN; default: the stored run_dir's");
      app.add_option("--csv", options->csv, "CSV output; default: eval.csv next to the checkpoint");
      app.add_option("overrides", options->request.overrides, "key=value overrides of the stored configuration");
      return CommandRunner([options] { return evaluate(*options); });
    });

}  // namespace
}  // namespace up::launch
