// GameFormer's level-k decoder (ref/gameformer.md §2.3): level 0 plus `decoder_levels` interaction levels.
//
// Dimensions: B batch, N = 1 + predicted neighbours, M modes, F future steps, S encoder tokens, d width.
//   encoding (B, S, d), mask (B, S), current_states (B, A, 5)
//   level 0: query[b,i,m] = encoding[b,i] + mode_emb[m] + agent_emb[i]; one shared CrossTransformer
//            per agent over the encoding -> content0 (B, N, M, d); GMMPredictor -> traj0, score0
//   level k: futures = FutureEncoder(detached traj_{k-1} xy) (B, N, M, d);
//            interaction = SelfTransformer(mean_m(futures · softmax(score_{k-1})));
//            CrossTransformer(content_{k-1} + futures, [interaction; encoding]) with agent i blind
//            to its own interaction token -> content_k, traj_k, score_k
//   traj (B, N, M, F, 4) offsets plus each agent's current xy; score (B, N, M)
//   env_encoding = content_K[:, 0] (B, M, d), the ego's final-level mode contents
// PyTorch loops over agents; here level 0 runs all agents' queries as one (B, N·M, d) sequence
// (same keys and mask for every agent, so K and V are projected once), and level k, whose mask
// differs per agent, runs B·N rows with the key sequence repeated per agent. Same arithmetic. The FutureEncoder is shared by all interaction levels
// (named under interaction_stage.0.future_encoder).
#pragma once

#include "core/model/attention_blocks.h"
#include "core/model/gmm_predictor.h"
#include "core/nn/embedding.h"
#include "core/nn/pooling.h"
#include "core/nn/softmax.h"

#include <vector>

namespace up::model {

struct DecodedLevel {
  Tensor trajectory;  // (B, N, M, F, 4)
  Tensor score;       // (B, N, M)
};

struct FutureEncoderCache {
  LinearCache linear_0, linear_2;
  ActivationCache relu;
  MaxPoolCache time_max;
};

class FutureEncoder {
 public:
  FutureEncoder() = default;
  FutureEncoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);
  // trajectory (B, N, M, F, 4) (only xy is read, detached), current (B, A, 5) -> (B, N, M, d)
  Tensor forward(const Tensor& trajectory, const Tensor& current, FutureEncoderCache* cache) const;
  void backward(const Tensor& dy, const FutureEncoderCache& cache) const;  // parameters only

 private:
  Linear linear_0_, linear_2_;
};

struct LevelCache {
  CrossTransformerCache query_encoder;
  GmmPredictorCache predictor;
  // level 0
  EmbeddingCache mode_embedding, agent_embedding;
  // level k >= 1
  FutureEncoderCache future_encoder;
  SelfTransformerCache interaction_encoder;
  SoftmaxCache previous_score_softmax;
  Tensor futures;  // (B, N, M, d) FutureEncoder output
};

struct DecoderCache {
  std::vector<LevelCache> levels;
  int64_t batch = 0, tokens = 0;
};

struct DecoderOutput {
  std::vector<DecodedLevel> levels;  // 0..K
  Tensor env_encoding;               // (B, M, d)
};

class PredictionDecoder {
 public:
  PredictionDecoder() = default;
  PredictionDecoder(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);

  DecoderOutput forward(const Tensor& encoding, const Mask& mask, const Tensor& current_states, const DropoutStep& step,
                        DecoderCache* cache) const;
  // dlevels: (dtrajectory, dscore) per level (empty tensors for none); denv (B, M, d) or empty.
  // Returns dencoding (B, S, d).
  Tensor backward(const std::vector<DecodedLevel>& dlevels, const Tensor& denv, DecoderCache& cache) const;

 private:
  struct InteractionStage {
    SelfTransformer interaction_encoder;
    CrossTransformer query_encoder;
    GmmPredictor decoder;
  };
  // content (B·N, M, d) -> level outputs with the current xy added
  DecodedLevel predict(const GmmPredictor& predictor, const Tensor& content, const Tensor& current,
                       const DropoutStep& step, GmmPredictorCache* cache) const;

  UniPlannerConfig config_;
  Embedding mode_embedding_, agent_embedding_;
  CrossTransformer initial_query_encoder_;
  GmmPredictor initial_predictor_;
  FutureEncoder future_encoder_;
  std::vector<InteractionStage> stages_;
};

// (B, S, d) -> (B·N, S, d), every batch row repeated N times, and its backward (sum over copies).
Tensor repeat_rows(const Tensor& x, int64_t copies);
Tensor repeat_rows_backward(const Tensor& dy, int64_t copies);

}  // namespace up::model
