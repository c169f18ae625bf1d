// One phase's training: the loop forward/backward → gradient average over ranks → clip → AdamW
// → MultiStepLR, with periodic checkpoints, exact resume, stop-signal handling, a rank-0
// progress line and a per-phase metrics file, and open-loop evaluation on held-out examples at
// the end.
//
// Every step goes through dist::DataParallel (dist/data_parallel.h): parameters broadcast from
// rank 0 at the start and after every resume, bucketed all-reduces started from the layers'
// gradient_ready hooks during backward (frozen parameters excluded), a non-finite loss or
// gradient on any rank skipped (or stopped on) by every rank alike, the step watchdog, and the
// periodic cross-rank parameter checksum.
//
// Exact resume: everything a step depends on is restored from the checkpoint (parameters,
// AdamW moments and step, epoch and position in the epoch, the step-seed generator's state);
// the batches are a function of (seed, epoch, position) (phases/training_batches.h); every reduction has a fixed order
// for a fixed world size. A resumed run therefore repeats the uninterrupted run bit for bit.
#pragma once

#include "dist/communicator.h"
#include "dist/data_parallel.h"
#include "phases/phase_model.h"
#include "phases/run_config.h"
#include "phases/run_directory.h"
#include "storage/checkpoint.h"
#include "storage/parameter_snapshot.h"

#include <string>
#include <vector>

namespace up::phases {

struct PhaseRunSettings {
  Phase phase = Phase::kGftm;
  PhaseSchedule schedule;
  std::string fingerprint;  // SHA-256 of what the phase's result depends on
  std::string config_text;  // canonical configuration of the run
  uint64_t seed = 0;
  CheckpointConfig checkpoint;
  int64_t progress_every_steps = 10;
  dist::DataParallelConfig data_parallel;
};

enum class PhaseOutcome { kCompleted, kSkipped, kStopped };

struct PhaseResult {
  PhaseOutcome outcome = PhaseOutcome::kCompleted;
  std::vector<storage::NamedValue> metrics;  // final train loss and held-out metrics
  std::string final_checkpoint;              // the phase's final checkpoint (empty when stopped)
};

// Runs (or skips, or resumes) the phase on `model`, whose store must already hold the phase's
// starting parameters (fresh initialisation plus what earlier phases handed over).
PhaseResult run_phase(PhaseModel& model, const PhaseRunSettings& settings, const RunDirectory& run_dir,
                      const dist::Communicator& comm);

// Held-out metrics over ranks: rank r evaluates examples r, r + W, ...; the sums and their
// denominators are all-reduced, so every rank returns the same "heldout_<name>" means (and
// "heldout_examples"). Collective.
std::vector<storage::NamedValue> evaluate_heldout(PhaseModel& model, const dist::Communicator& comm);
// The "heldout_<name>" means of every rank's sums (the same names on every rank). Collective.
std::vector<storage::NamedValue> reduce_metric_sums(const MetricSums& sums, const dist::Communicator& comm);

double metric_value(const std::vector<storage::NamedValue>& metrics, std::string_view name);  // NaN if absent

}  // namespace up::phases
