// A tiny three-phase pipeline with known structure, for testing the coordinator's mechanics
// (skip, resume, checkpoints, freezing, ranks) without the real networks.
//
//   x (4) from Rng(data_seed, example); target t = Σ x_j · (j + 1) / 4
//   phase gftm:  ŷ = a·(W x)                    trains gftm.w (3, 4) and gftm_head.a (3)
//   phase main:  ŷ = b·(W x) + c·x              gftm.w frozen; trains main.b (3), main.c (4)
//   phase hftdn: ŷ = b·(W x) + c·x + d·x        gftm.w, main.* frozen; trains hftdn.d (4)
//   loss = mean (ŷ − t)² over the batch; held-out metrics are |ŷ − t| under the open-loop names.
// Gradients follow the PhaseModel contract (accumulate, mean over the given examples), and the
// frozen parameters get no gradient at all. `stop_after_calls` makes train_batch request a stop
// (as SIGTERM would) on its n-th call, to interrupt a run at a chosen step.
#pragma once

#include "phases/phase_model.h"

namespace up::testing {

struct ToyPipelineOptions {
  int64_t train_examples = 48;
  int64_t heldout_examples = 10;
  int64_t stop_after_calls = -1;  // -1: never
};

class ToyPipeline : public phases::PipelineSteps {
 public:
  explicit ToyPipeline(ToyPipelineOptions options) : options_(options) {}
  void prepare_data(const phases::RunConfig&, bool) override {}
  std::unique_ptr<phases::PhaseModel> make_model(phases::Phase phase, const phases::RunConfig& config,
                                                 const std::string& dictionary_path) override;
  void build_dictionary(const phases::RunConfig& config, const std::string& path,
                        const dist::Communicator& comm) override;

  int64_t train_calls = 0;  // train_batch calls over every model this pipeline made

 private:
  ToyPipelineOptions options_;
};

}  // namespace up::testing
