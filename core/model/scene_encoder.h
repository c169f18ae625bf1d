// GameFormer's scene encoder with UniPlanner's prior token (ref/gameformer.md §2.2, ref/uniplanner.md §4).
//
// Dimensions: B batch, A = 1 + neighbours actors, H history frames, S tokens, d width.
//   ego_agent_past (B, H, 7), neighbor_agents_past (B, A-1, H, 11), lanes (B, El, Pl, 7),
//   crosswalks (B, Ec, Pc, 3), prior (B, d) or empty
//   actors   = [ego[..., :5]; neighbours[..., :5]]                        (B, A, H, 5)
//   tokens   = [ego LSTM; neighbour LSTMs; lane tokens; crosswalk tokens; prior_projection(prior)]
//   mask     = [actor's current x+y+ψ+vx+vy == 0 (quirk 2); map masks; prior never masked]
//   encoding = fusion_encoder(tokens, mask)                                (B, S, d)
// Parameter names: encoder.ego_encoder.motion.*, encoder.agent_encoder.motion.* (2-layer LSTMs,
// last step), encoder.lane_encoder.*, encoder.crosswalk_encoder.*, encoder.fusion_encoder.layers.i.*,
// encoder.prior_projection.* (only with use_gftm).
#pragma once

#include "core/model/vector_map_encoder.h"
#include "core/nn/lstm.h"
#include "core/nn/transformer_encoder_layer.h"

#include <vector>

namespace up::model {

struct SceneEncoderInputs {
  const Tensor* ego_agent_past = nullptr;        // (B, H, 7)
  const Tensor* neighbor_agents_past = nullptr;  // (B, A-1, H, 11)
  const Tensor* lanes = nullptr;                 // (B, El, Pl, 7)
  const Tensor* crosswalks = nullptr;            // (B, Ec, Pc, 3)
};

struct SceneEncoding {
  Tensor encoding;        // (B, S, d)
  Mask mask;              // (B, S) true = ignore
  Tensor current_states;  // (B, A, 5) every actor's [x, y, ψ, vx, vy] at t0
};

struct SceneEncoderCache {
  LstmCache ego, agents;
  VectorMapEncoderCache lanes, crosswalks;
  LinearCache prior_projection;
  std::vector<TransformerEncoderLayerCache> layers;
  Shape ego_shape, neighbor_shape;  // (B, H, 7), (B, A-1, H, 11)
  int64_t lane_tokens = 0, crosswalk_tokens = 0;
};

class SceneEncoder {
 public:
  SceneEncoder() = default;
  SceneEncoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);

  SceneEncoding forward(const SceneEncoderInputs& inputs, const Tensor& prior, const DropoutStep& step,
                        SceneEncoderCache* cache) const;
  // dencoding (B, S, d) -> dprior (B, d) (empty without the prior token).
  Tensor backward(const Tensor& dencoding, SceneEncoderCache& cache) const;

 private:
  UniPlannerConfig config_;
  Lstm ego_encoder_, agent_encoder_;
  VectorMapEncoder lane_encoder_, crosswalk_encoder_;
  std::vector<TransformerEncoderLayer> layers_;
  Linear prior_projection_;
};

// x (B, T, D) -> x[:, T-1] (B, D) and its backward (B, D) -> (B, T, D) zero but the last step.
Tensor last_step(const Tensor& x);
Tensor last_step_backward(const Tensor& dy, const Shape& x_shape);

}  // namespace up::model
