// The layout of a run directory, and choosing which checkpoint to resume from.
//
//   RUN_DIR/config.txt                        canonical configuration of the latest start
//   RUN_DIR/checkpoints/<phase>-step-<NNNNNNNNN>.ckpt   periodic (last N kept per phase)
//   RUN_DIR/checkpoints/<phase>-final.ckpt    each phase's result (never pruned)
//   RUN_DIR/dictionary.bin (+ dictionary.fingerprint)   the trajectory dictionary
//   RUN_DIR/metrics/<phase>.jsonl             one JSON object per epoch and one per evaluation
//   RUN_DIR/final.ckpt                        the finished run's final checkpoint
//   RUN_DIR/results.md                        the results table
#pragma once

#include "phases/phase_model.h"
#include "storage/checkpoint.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace up::phases {

class RunDirectory {
 public:
  explicit RunDirectory(std::string root);

  const std::string& root() const { return root_; }
  void create() const;  // makes root, checkpoints/ and metrics/; removes stale *.tmp files

  std::string step_checkpoint(Phase phase, int64_t step) const;
  std::string final_checkpoint(Phase phase) const;
  std::string run_final_checkpoint() const { return root_ + "/final.ckpt"; }
  std::string dictionary() const { return root_ + "/dictionary.bin"; }
  // The dictionary of the run holding `checkpoint` (RUN_DIR/final.ckpt or RUN_DIR/checkpoints/*.ckpt).
  static std::string dictionary_next_to(const std::string& checkpoint);
  std::string dictionary_fingerprint() const { return root_ + "/dictionary.fingerprint"; }
  std::string metrics(Phase phase) const;
  std::string results() const { return root_ + "/results.md"; }
  std::string config_text() const { return root_ + "/config.txt"; }

  // The phase's periodic checkpoints, highest step first.
  std::vector<std::string> step_checkpoints(Phase phase) const;
  // Deletes all but the newest `keep` periodic checkpoints of the phase.
  void prune_step_checkpoints(Phase phase, int64_t keep) const;

 private:
  std::string root_;
};

// The newest checkpoint among `candidates` (newest first) that reads back intact and whose
// phase fingerprint is `fingerprint`. Each one skipped is logged as a warning saying why
// ("falling back to the previous checkpoint"). nullopt when none qualifies.
std::optional<storage::CheckpointState> newest_good_checkpoint(const std::vector<std::string>& candidates,
                                                               const std::string& fingerprint,
                                                               std::string* chosen_path = nullptr);

}  // namespace up::phases
