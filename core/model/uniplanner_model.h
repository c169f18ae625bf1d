// The UniPlanner network (ref/uniplanner.md): GFTM prior -> S2D -> GameFormer encoder (with the prior
// token) -> level-k decoder -> NeuralPlanner head, plus HFTDN's guide in phase III and inference.
// This is the API the phase trainers of phases II and III call: build from a config, pick a mode
// (which freezes what the phase does not train), then forward + loss + backward per batch, or
// evaluate. Phase I trains the GFTM alone (core/model/gftm_pretraining.h, L_Plan of paper eq. 2 on
// pairs), from the same seed to the same initial values; its result is handed to this network.
//
//   mode             trains                              S2D mask   HFTDN   loss
//   kMain            encoder, decoder, planner, s2d      on         off     L_Main = L_Plan + L_Pred
//   kHftdn           hftdn.*                             off        on      L_Plan
//   kInference       nothing                             off        on      (reported: L_Plan, L_Pred)
// Frozen modules do no backward work at all: GFTM never back-propagates after phase I, and in
// phase III only the planner MLP's input gradient (for the injection) is computed.
//
// Batch dimensions: B samples, F future steps, K candidates. Inputs are a SceneBatch (core/data/scene.h)
// at the config's sizes plus, for HFTDN, candidates (B, K, F, 3) from the dictionary retrieval.
// Backward ACCUMULATES into the parameter store's gradient block; the caller zeroes it.
#pragma once

#include "core/data/scene.h"
#include "core/model/gftm.h"
#include "core/model/hftdn_guide.h"
#include "core/model/model_losses.h"
#include "core/model/neural_planner.h"
#include "core/model/open_loop_metrics.h"
#include "core/model/prediction_decoder.h"
#include "core/model/s2d.h"
#include "core/model/scene_encoder.h"

#include <memory>
#include <string_view>

namespace up::model {

// What the network runs as: phase II (kMain), phase III (kHftdn) or a trained planner (kInference).
// The pipeline's phases map onto it in phases/uniplanner_pipeline.cpp.
enum class Mode { kMain, kHftdn, kInference };
std::string_view mode_name(Mode mode);  // "main", "hftdn", "inference"

struct ModelInputs {
  const SceneBatch* scene = nullptr;
  const Tensor* candidates = nullptr;  // (B, K, F, 3); needed when HFTDN runs
};

struct ModelOutputs {
  Tensor plan;                       // (B, F, 3)
  std::vector<DecodedLevel> levels;  // (B, N, M, F, 4), (B, N, M) per level
  Tensor s2d_mask;                   // (B, d) in phase II with S2D, else empty
};

struct StepResult {
  float loss = 0.0f;              // the mode's objective
  float loss_plan = 0.0f;         // L_Plan
  float loss_gmm = 0.0f;          // L_Pred's NLL part, summed over levels
  float loss_score = 0.0f;        // L_Pred's score CE part
  float s2d_masked_share = 0.0f;  // share of prior features S2D masked (phase II), else 0
  OpenLoopMetrics metrics;
  ModelOutputs outputs;
};

struct ModelCache {
  Tensor prior;  // (B, d) GFTM prior before S2D
  S2dCache s2d;
  SceneEncoderCache encoder;
  DecoderCache decoder;
  NeuralPlannerCache planner;
  HftdnGuideCache hftdn;
  PredictionLossCache prediction_loss;
  PlannerLossCache planner_loss;
};

// The network's GFTM, which phase I pre-trains.
GftmConfig gftm_config(const UniPlannerConfig& config);

class UniPlannerModel {
 public:
  UniPlannerModel(const UniPlannerConfig& config, uint64_t seed);

  const UniPlannerConfig& config() const { return config_; }
  ParameterStore& parameters() { return store_; }
  const ParameterStore& parameters() const { return store_; }

  // Freezes every parameter the mode does not train (table above) and remembers the mode.
  void set_mode(Mode mode);

  // Phase II / III: forward, loss, backward (accumulating gradients) for one batch.
  StepResult train_step(const ModelInputs& inputs, const DropoutStep& step);
  // Inference-mode forward (no dropout, mask off, HFTDN when enabled), losses and open-loop metrics.
  StepResult evaluate(const ModelInputs& inputs);
  // The forward pass alone, in `mode`'s configuration; cache may be null.
  ModelOutputs forward(const ModelInputs& inputs, Mode mode, const DropoutStep& step, ModelCache* cache) const;

  int64_t parameter_count() const { return store_.numel(); }
  const Gftm& gftm() const { return *gftm_; }

 private:
  StepResult losses(const ModelInputs& inputs, Mode mode, ModelOutputs outputs, ModelCache* cache) const;
  void backward(ModelCache& cache);  // of the mode's loss, dL/dL = 1

  UniPlannerConfig config_;
  ParameterStore store_;
  Mode mode_ = Mode::kInference;
  std::unique_ptr<Gftm> gftm_;
  // Phase I's head (core/model/gftm_pretraining.h), never run here: its parameters, handed over
  // from phase I and frozen, stay in the network's checkpoints.
  std::unique_ptr<GftmHead> gftm_head_;
  std::unique_ptr<S2d> s2d_;
  std::unique_ptr<SceneEncoder> encoder_;
  std::unique_ptr<PredictionDecoder> decoder_;
  std::unique_ptr<NeuralPlanner> planner_;
  std::unique_ptr<HftdnGuide> hftdn_;
};

}  // namespace up::model
