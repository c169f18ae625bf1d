// GameFormer's NeuralPlanner head (ref/gameformer.md §2.4) with HFTDN's injection point.
//
//   env_encoding (B, M, d) the ego's mode contents; route_lanes (B, R, P, 3); initial_state (B, 5);
//   guide (B, 2d) or empty (HFTDN's zero-initialised injection, ref/uniplanner.md §7)
//   route tokens  = VectorMapEncoder(route_lanes), mask[:, 0] forced valid        (B, R·P/S, d)
//   route_encoding = CrossTransformer(env_encoding, route tokens)                 (B, M, d)
//   pooled  = max over modes of [env_encoding; route_encoding] (+ guide)          (B, 2d)
//   control = Linear(2d, d) - ELU - Dropout - Linear(d, F·2)                      (B, F, 2)
//   plan    = kinematic roll-out(control, initial_state)                          (B, F, 3)
// Names: planner.route_encoder.*, planner.route_fusion.*, planner.plan_decoder.0 / .3
#pragma once

#include "core/model/attention_blocks.h"
#include "core/model/kinematic_rollout.h"
#include "core/model/vector_map_encoder.h"

namespace up::model {

struct NeuralPlannerCache {
  VectorMapEncoderCache route_encoder;
  CrossTransformerCache route_fusion;
  MaxPoolCache mode_max;
  LinearCache decoder_0, decoder_3;
  ActivationCache elu;
  DropoutCache dropout;
  RolloutCache rollout;
};

struct NeuralPlannerGrads {
  Tensor env_encoding;  // (B, M, d), empty unless asked
  Tensor guide;         // (B, 2d), empty unless asked
};

class NeuralPlanner {
 public:
  NeuralPlanner() = default;
  NeuralPlanner(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);

  Tensor forward(const Tensor& env_encoding, const Tensor& route_lanes, const Tensor& initial_state,
                 const Tensor& guide, const DropoutStep& step, NeuralPlannerCache* cache) const;
  // dplan (B, F, 3). With need_env_grad false the route and mode branches are not back-propagated
  // (phase III: only the pooled feature's gradient, for the guide, is needed).
  NeuralPlannerGrads backward(const Tensor& dplan, const NeuralPlannerCache& cache, bool need_env_grad,
                              bool need_guide_grad) const;

 private:
  UniPlannerConfig config_;
  VectorMapEncoder route_encoder_;
  CrossTransformer route_fusion_;
  Linear decoder_0_, decoder_3_;
  Dropout dropout_;
};

}  // namespace up::model
