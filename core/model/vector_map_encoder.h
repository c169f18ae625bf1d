// GameFormer's VectorMapEncoder (ref/gameformer.md §2.1): polylines -> map tokens and their mask.
//
//   polylines (B, E, P, D) -> tokens (B, E·P/S, d), mask (B, E·P/S) true = ignore
//   point_net = Linear(D, d/4) - ReLU - Linear(d/4, d/2) - ReLU - Linear(d/2, d)   per point
//   + sinusoidal positional encoding over the point index, dropout  (position_encode)
//   max-pool every S = segment consecutive points into one token
//   mask: a token is ignored when any of its S points has x exactly 0 (padding, quirk 3)
// Backward accumulates the point net's gradients; the polylines are data (no input gradient).
#pragma once

#include "core/model/uniplanner_config.h"
#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/linear.h"
#include "core/nn/pooling.h"
#include "core/tensor/mask.h"

#include <string>

namespace up::model {

struct VectorMapEncoderCache {
  LinearCache linear_0, linear_2, linear_4;
  ActivationCache relu_1, relu_3;
  DropoutCache dropout;
  MaxPoolCache segment_max;  // over (B·E·P/S, S, d)
  Shape polyline_shape;      // (B, E, P, D)
};

struct MapTokens {
  Tensor tokens;  // (B, E·P/S, d)
  Mask mask;      // (B, E·P/S)
};

class VectorMapEncoder {
 public:
  VectorMapEncoder() = default;
  VectorMapEncoder(ParameterStore& store, const std::string& prefix, int64_t map_dim, int64_t points,
                   const UniPlannerConfig& config, Rng& rng);
  MapTokens forward(const Tensor& polylines, const DropoutStep& step, VectorMapEncoderCache* cache) const;
  void backward(const Tensor& dtokens, const VectorMapEncoderCache& cache) const;

 private:
  std::string name_;
  int64_t map_dim_ = 0, points_ = 0, segment_ = 10, d_ = 0;
  Linear linear_0_, linear_2_, linear_4_;
  Tensor positional_table_;  // (P, d)
  Dropout dropout_;
};

}  // namespace up::model
