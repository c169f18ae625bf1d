// Training data from the closed-loop world: scenes of closed-loop scenarios (core/simulation/
// expert_scenes.h: the simulator's observation path, the expert's logged future as the label) in
// the directory layout the trainer reads (phases/synthetic_data.h): DIR/scenes/{train,heldout}/
// *.npz, plus DIR/pairs/{train,heldout}/ GFTM trajectory pairs from data's synthetic generator
// (the closed-loop world has no pair source of its own). No SYNTHETIC marker: the trainer uses the
// directory as prepared data (`train ... data.dir=DIR`).
//
// Seeds: training scenarios come from their own seed stream (sample_seed of a tagged training
// seed), and every scenario an evaluation split with `avoid` could contain (synth-random's sample
// and all synth-hard candidates, evaluation_candidate_specs) is skipped, so training and
// evaluation scenarios are disjoint by construction, not by chance.
#pragma once

#include "phases/closed_loop_evaluation.h"

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace up::phases {

struct ClosedLoopDataOptions {
  std::string dir;               // output directory (the trainer's data.dir)
  uint64_t seed = 7;             // training scenario stream
  int train_per_type = 16;       // scenarios per type for scenes/train (16 x 8: see closed_loop.md)
  int heldout_per_type = 1;      // further scenarios per type for scenes/heldout
  int samples_per_scenario = 8;  // scenes per scenario, evenly spaced over the simulated span
  int pairs = 2048;              // GFTM pairs/train
  int heldout_pairs = 128;       // GFTM pairs/heldout
  // The evaluation splits to stay clear of: their seed and, generously, their largest sizes.
  SplitOptions avoid{.name = "synth-random",
                     .per_type = 64,
                     .hard_candidates_per_type = 256,
                     .seed = 2026,
                     .types = {},
                     .cache_dir = {}};
};

struct TrainingSpecs {
  std::vector<ScenarioSpec> train, heldout;
  int skipped = 0;  // stream seeds dropped because an evaluation split could contain them
};

// (type, seed) of every scenario an evaluation split with these options could contain.
std::set<std::pair<std::string, uint64_t>> evaluation_scenarios(const SplitOptions& avoid);

// The training stream, per type: the first train_per_type seeds not in `avoid` go to train, the
// next heldout_per_type to heldout.
TrainingSpecs training_specs(uint64_t seed, int train_per_type, int heldout_per_type,
                             const std::set<std::pair<std::string, uint64_t>>& avoid);

// Writes DIR/scenes/{train,heldout}, DIR/pairs/{train,heldout} and DIR/closed_loop_data.txt (the
// options and every scenario used). Returns the specs written.
TrainingSpecs write_closed_loop_training_data(const ClosedLoopDataOptions& options);

}  // namespace up::phases
