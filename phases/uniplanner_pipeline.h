// The real pipeline steps: the UniPlanner network (core/model/) trained in its three phases on
// the run's data (phases/synthetic_data.h), and the trajectory dictionary (core/dictionary/).
//
// Training examples are streamed from the packed training shards and held-out examples read
// chunk by chunk from the held-out shards (split_shard(), both packed by prepare_data); the
// dictionary is built across the ranks from the packed training pairs
// (phases/dictionary_build_shards.h), so no split is ever read into memory whole.
//
//   phase  examples              train_records                       held-out metrics
//   gftm   auxiliary pairs       L_Plan of the GFTM pre-training     loss (L_Plan), ADE, FDE, AHE, FHE
//                                (its own store: GFTM and head only)
//   main   primary scenes        L_Main (GFTM frozen, S2D mask on)   loss, ADE, FDE, AHE, FHE
//   hftdn  primary scenes + the  L_Plan (all but HFTDN frozen)       loss, ADE, FDE, AHE, FHE
//          dictionary's top-K
// Held-out scenes are evaluated in inference mode (mask off, HFTDN when enabled). Phase II's
// evaluation passes all-zero candidates to HFTDN, whose zero-initialised injection makes its
// contribution exactly 0 before phase III, so the figures are those of the phase II network.
#pragma once

#include "core/data/scene.h"
#include "core/model/uniplanner_config.h"
#include "phases/heldout_examples.h"
#include "phases/phase_model.h"

#include <memory>
#include <string>
#include <vector>

namespace up::phases {

// The network configuration a run configuration describes (scene sizes stay GameFormer's).
model::UniPlannerConfig network_config(const RunConfig& config);

// The network of `phase` for evaluation only, on `heldout` scenes (no training data); for the
// HFTDN phase `dictionary_path` gives the candidates. The caller loads its parameters.
std::unique_ptr<PhaseModel> make_evaluation_model(Phase phase, const RunConfig& config, HeldoutExamples heldout,
                                                  const std::string& dictionary_path);

class UniPlannerPipeline : public PipelineSteps {
 public:
  void prepare_data(const RunConfig& config, bool is_root) override;
  std::unique_ptr<PhaseModel> make_model(Phase phase, const RunConfig& config,
                                         const std::string& dictionary_path) override;
  void build_dictionary(const RunConfig& config, const std::string& path, const dist::Communicator& comm) override;
};

}  // namespace up::phases
