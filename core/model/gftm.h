// The Gradient-Free Trajectory Mapper (ref/uniplanner.md §3), its pre-training head and L_Plan.
//
//   history (B, 20, 5) ─┬─ LSTM(5→d) (B, 20, d) ─ max over time (B, d) ─┐
//                       └─ GRU(5→d)  (B, 20, d) ─ max over time (B, d) ─┴─ concat (B, 2d)
//                          ─ Linear(2d→d) + ReLU ─ prior F_GFTM (B, d)
//   pre-training head: prior ─ Linear(d→2d) + ReLU ─ Linear(2d→240) ─ future (B, 80, 3)
//   L_Plan = Huber(x̂ŷ, xy) + Huber(ψ̂, ψ)     (δ = 1, each a mean over its elements)
//
// Parameter names: gftm.lstm.*, gftm.gru.*, gftm.fusion.{weight,bias}, gftm_head.0.*, gftm_head.2.*
// (the head is an nn.Sequential(Linear, ReLU, Linear) in PyTorch terms).
// After phase I, set_frozen("gftm") makes Gftm::backward a no-op (no branch back-propagates a
// single step: lstm().backward_time_steps() and gru()'s stay put).
#pragma once

#include "core/nn/gru.h"
#include "core/nn/linear.h"
#include "core/nn/lstm.h"
#include "core/nn/smooth_l1_loss.h"

#include <cstdint>
#include <vector>

namespace up {

struct GftmConfig {
  int64_t history_features = 5;  // x, y, ψ, v, ω
  int64_t hidden = 256;          // d
  int64_t future_steps = 80;
  int64_t future_features = 3;  // x, y, ψ
};

// Max over the steps of a time-major (T, B, D) sequence, remembering where each maximum was
// (the first one on ties; a NaN counts as the largest, so it propagates, as in torch.max). The branches'
// outputs stay time-major: no layout copy.
struct StepMaxCache {
  Shape input_shape;            // (T, B, D)
  std::vector<int32_t> argmax;  // (B, D) the step of each maximum
};
Tensor max_over_steps_forward(const Tensor& x, StepMaxCache* cache);  // (T, B, D) -> (B, D)
// dy (B, D) -> dx (T, B, D), written into dx's buffer (reused when its shape matches).
void max_over_steps_backward(const Tensor& dy, const StepMaxCache& cache, Tensor& dx);

struct GftmCache {
  LstmCache lstm;
  GruCache gru;
  StepMaxCache lstm_max, gru_max;
  Tensor branch_grad;  // (T, B, d) dL/dh of one branch, reused by both
  LinearCache fusion;
  Tensor prior;  // (B, d) ReLU output, its sign is the ReLU mask
};

class Gftm {
 public:
  Gftm() = default;
  Gftm(ParameterStore& store, GftmConfig config, Rng& rng);

  // history (B, T, 5) -> prior (B, d). cache may be null.
  Tensor forward(const Tensor& history, GftmCache* cache) const;
  // dprior (B, d): accumulates the GFTM's gradients. The history is data (no input gradient).
  // When every gftm.* parameter is frozen this returns at once.
  void backward(const Tensor& dprior, GftmCache& cache) const;
  bool trainable() const;

  const GftmConfig& config() const { return config_; }
  const Lstm& lstm() const { return lstm_; }
  const Gru& gru() const { return gru_; }

 private:
  GftmConfig config_;
  Lstm lstm_;
  Gru gru_;
  Linear fusion_;
};

struct GftmHeadCache {
  LinearCache hidden, output;
  Tensor hidden_activation;  // (B, 2d) after ReLU
};

// The phase-I pre-training head, prior (B, d) -> future (B, 80, 3).
class GftmHead {
 public:
  GftmHead() = default;
  GftmHead(ParameterStore& store, const GftmConfig& config, Rng& rng);
  Tensor forward(const Tensor& prior, GftmHeadCache* cache) const;
  Tensor backward(const Tensor& dfuture, const GftmHeadCache& cache) const;  // -> dprior (B, d)

 private:
  GftmConfig config_;
  Linear hidden_;  // gftm_head.0: d -> 2d
  Linear output_;  // gftm_head.2: 2d -> future_steps * future_features
};

// L_Plan of paper eq. 2 on (B, 80, 3) trajectories.
struct PlanLossCache {
  SmoothL1Cache position, heading;
  Shape shape;  // (B, 80, 3)
};
float plan_loss_forward(const Tensor& predicted, const Tensor& target, PlanLossCache* cache);
Tensor plan_loss_backward(float dloss, const PlanLossCache& cache);  // -> dpredicted (B, 80, 3)

}  // namespace up
