// The coordinator: the paper's pipeline (ref/uniplanner.md §8) from data to a trained planner.
//
//   data (generated when absent) → I GFTM pre-training → II main network (GFTM frozen, S2D on)
//   → dictionary → III HFTDN (everything else frozen, mask off) → RUN_DIR/final.ckpt + results
//
// Each phase has a fingerprint: the SHA-256 of the configuration keys its result depends on,
// chained with the fingerprints of the phases it builds on. A phase whose final checkpoint
// exists with the current fingerprint is skipped; an interrupted phase resumes from its newest
// good checkpoint. Parameters handed from one phase to the next (GFTM into II, everything into
// III) are checked bit-identical at the end of the phase that kept them frozen.
// Ablations: without GFTM phase I is skipped (no prior token); without HFTDN the dictionary and
// phase III are skipped; S2D is a switch inside the main network.
#pragma once

#include "dist/communicator.h"
#include "phases/phase_model.h"
#include "phases/phase_runner.h"
#include "phases/run_config.h"

#include <string>
#include <vector>

namespace up::phases {

struct PhaseReport {
  std::string phase;    // "gftm", "main", "dictionary", "hftdn"
  std::string outcome;  // "trained", "skipped (done)", "off (ablation)", "built", ...
  std::vector<storage::NamedValue> metrics;
};

struct RunReport {
  bool finished = false;  // false when stopped by a signal (resume by running again)
  std::vector<PhaseReport> phases;
  std::string final_checkpoint;
};

// The fingerprint of each stage for this configuration.
std::string stage_fingerprint(const RunConfig& config, Stage stage);

RunReport run_pipeline(const RunConfig& config, PipelineSteps& steps, const dist::Communicator& comm);

// A Markdown table: per phase the outcome, final training loss, held-out loss and ADE, FDE, AHE, FHE.
std::string results_table(const RunReport& report);

}  // namespace up::phases
