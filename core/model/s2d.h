// Sparse-to-Dense (S2D, ref/uniplanner.md §4): a learned binary mask over the GFTM prior, phase II only.
//
//   prior  (B, d)  F_GFTM, from the frozen GFTM (no gradient flows into it)
//   F_a = F + θ;  p = σ(gate(F_a));  m = [p > ε];  out = F ⊙ m_st,  m_st = m + p − stop_grad(p)
//
// The threshold has no gradient; θ (zero-initialised) and the gate Linear learn through the
// straight-through estimator: ∂out/∂p = F. With masking off (phase III, inference) out = F.
// Parameters: <prefix>.theta (d), <prefix>.gate.weight (d, d), <prefix>.gate.bias (d).
#pragma once

#include "core/nn/linear.h"

#include <string>

namespace up::model {

struct S2dCache {
  Tensor prior;        // (B, d) F
  Tensor probability;  // (B, d) p
  LinearCache gate;
};

class S2d {
 public:
  S2d() = default;
  S2d(ParameterStore& store, const std::string& prefix, int64_t d, float threshold, Rng& rng);

  // Masks the prior; *mask (B, d) receives m (1 kept, 0 masked) when not null.
  Tensor forward(const Tensor& prior, S2dCache* cache, Tensor* mask) const;
  // dout (B, d): accumulates dθ and the gate's gradients. The prior gets no gradient (frozen GFTM).
  void backward(const Tensor& dout, const S2dCache& cache) const;

  float threshold() const { return threshold_; }

 private:
  std::string name_;
  float threshold_ = 0.7f;
  ParamRef theta_;  // (d)
  Linear gate_;     // d -> d
};

// Share of masked features, 1 − mean(m), in [0, 1].
float masked_share(const Tensor& mask);

}  // namespace up::model
