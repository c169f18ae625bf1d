// HFTDN's guide module (ref/uniplanner.md §7): retrieved futures -> a planning guide for the planner.
//
//   candidates (B, K, F, 3) the K retrieved dictionary futures, in score order (data)
//   env_encoding (B, M, d) the ego's mode contents (frozen main network: no gradient)
//   UDTGM: one shared LSTM(3 -> d) per candidate, last hidden state            (B, K, d)
//          n = groups of K/n consecutive candidates: mean in a group, max over groups -> Q (B, d)
//   R = MHA(Q, env_encoding, env_encoding)                                     (B, d)
//   guide = injection(R), a Linear(d, 2d) zero-initialised                      (B, 2d)
// With the zero injection, phase III starts exactly where phase II ended.
// Names: hftdn.udtgm.*, hftdn.cross_attention.*, hftdn.injection.*
#pragma once

#include "core/model/uniplanner_config.h"
#include "core/nn/linear.h"
#include "core/nn/lstm.h"
#include "core/nn/multihead_attention.h"
#include "core/nn/pooling.h"

namespace up::model {

struct HftdnGuideCache {
  LstmCache udtgm;
  Shape candidate_shape;  // (B, K, F, 3)
  MeanPoolCache group_mean;
  MaxPoolCache group_max;
  MultiheadAttentionCache cross_attention;
  LinearCache injection;
};

class HftdnGuide {
 public:
  HftdnGuide() = default;
  HftdnGuide(ParameterStore& store, const std::string& prefix, const UniPlannerConfig& config, Rng& rng);

  Tensor forward(const Tensor& candidates, const Tensor& env_encoding, const DropoutStep& step,
                 HftdnGuideCache* cache) const;
  void backward(const Tensor& dguide, HftdnGuideCache& cache) const;  // parameters only

 private:
  UniPlannerConfig config_;
  Lstm udtgm_;
  MultiheadAttention cross_attention_;
  Linear injection_;
};

}  // namespace up::model
