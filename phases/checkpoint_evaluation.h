// Open-loop evaluation of a trained checkpoint (`uniplanner eval`): the network is rebuilt from
// the configuration stored in the checkpoint (plus overrides), its parameters loaded, and the
// held-out scenes evaluated in inference mode. Under mpirun every rank reads and evaluates its
// own share of the scene files (file p goes to rank p % W) and the sums are all-reduced.
//
// Figures (ref/gameformer.md §4): planner ADE, FDE (m), AHE, FHE (rad) as means over scenes, the
// predictor's minADE, minFDE (m) as means over valid neighbours, and the loss of the phase.
#pragma once

#include "dist/communicator.h"
#include "storage/checkpoint.h"

#include <string>
#include <vector>

namespace up::phases {

struct CheckpointEvaluationRequest {
  std::string checkpoint;              // a main or hftdn checkpoint, or RUN_DIR/final.ckpt
  std::string data;                    // empty: the stored data.dir; DIR/scenes/heldout if present, else DIR
  std::string dictionary;              // empty: the stored run_dir's dictionary (HFTDN checkpoints)
  std::vector<std::string> overrides;  // key=value, applied to the stored configuration
};

struct CheckpointEvaluation {
  std::string phase;                         // the checkpoint's phase
  std::string scene_directory;               // where the scenes were read
  std::vector<storage::NamedValue> metrics;  // heldout_{loss, ade, fde, ahe, fhe, min_ade, min_fde, examples}
};

CheckpointEvaluation evaluate_checkpoint(const CheckpointEvaluationRequest& request, const dist::Communicator& comm);

// The figures as a Markdown table and as CSV (a header line and one row).
std::string evaluation_table(const CheckpointEvaluation& evaluation);
std::string evaluation_csv(const CheckpointEvaluation& evaluation);

}  // namespace up::phases
