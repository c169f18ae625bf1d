// The paper's ablation (Tables 4-5): the eight GFTM / S2D / HFTDN configurations trained through
// the coordinator and scored closed loop (NR-CLS, R-CLS) on synth-random and synth-hard.
//
// Training is shared wherever the coordinator's stage fingerprints say two configurations are
// identical. The main network depends on GFTM and S2D but not on HFTDN, so four training runs
// (one per main network) give all eight rows: each run trains with HFTDN on, its
// checkpoints/main-final.ckpt is the row without HFTDN and its final.ckpt the row with it.
//   run dir                 main network                         rows (HFTDN off / on)
//   RUN_DIR/baseline        no prior token                        1 / 2
//   RUN_DIR/gftm_s2d        S2D-masked pre-trained GFTM prior     7 / 8
//   RUN_DIR/gftm            pre-trained GFTM prior                3 / 5
//   RUN_DIR/s2d             S2D-masked prior of an untrained GFTM 4 / 6
// The GFTM pre-training and the dictionary are made once: a stage's result already made by an
// earlier run with the same fingerprint is put into the next run directory, where the
// coordinator then skips that stage (both are copied: the GFTM checkpoint holds the GFTM and its
// head only, the same for every main network).
// Choice: our network has no S2D without a prior to mask, so "S2D without GFTM" (rows 4, 6) masks
// the prior of a GFTM that was never pre-trained (gftm.epochs=0: a frozen random history encoder).
#pragma once

#include "dist/communicator.h"
#include "phases/closed_loop_evaluation.h"
#include "phases/phase_model.h"
#include "phases/run_config.h"

#include <string>
#include <vector>

namespace up::phases {

struct AblationSwitches {
  bool hftdn = false, gftm = false, s2d = false;
};

// The rows of Tables 4-5, in the paper's order.
const std::vector<AblationSwitches>& paper_ablation_rows();

struct AblationRowResult {
  AblationSwitches switches;
  std::string checkpoint;  // the checkpoint simulated
  // [synth-random, synth-hard] x100: the network with the planning stack ("uniplanner", the
  // paper's setting) and its bare plan ("uniplanner_raw").
  double nr_cls[2] = {0.0, 0.0};
  double r_cls[2] = {0.0, 0.0};
  double raw_nr_cls[2] = {0.0, 0.0};
  double raw_r_cls[2] = {0.0, 0.0};
};

struct AblationResult {
  bool finished = false;  // false when a training run was stopped by a signal
  std::vector<AblationRowResult> rows;
  int scenarios[2] = {0, 0};  // per split
};

// Trains the four main networks (and their HFTDN) under base.run_dir, in the order above, and simulates the eight
// rows; `split` gives per_type, hard candidates, seed and types (its name is ignored).
AblationResult run_ablation(const RunConfig& base, const SplitOptions& split, PipelineSteps& steps,
                            const dist::Communicator& comm);

// The two tables in the paper's layout (HFTDN | GFTM | S2D | NR-CLS | R-CLS, with the stack), one
// per split, with the raw network's NR-CLS and R-CLS beside them.
std::string ablation_markdown(const AblationResult& result);
// split,hftdn,gftm,s2d,nr_cls,r_cls,raw_nr_cls,raw_r_cls,checkpoint
std::string ablation_csv(const AblationResult& result);

}  // namespace up::phases
