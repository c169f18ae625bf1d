// GameFormer's differentiable kinematic roll-out (NeuralPlanner.dynamics_layer, ref/gameformer.md §2.4):
// controls (acceleration, curvature) per step -> ego poses, dt = 0.1 s.
//
//   controls       (B, F, 2)  [a, c] raw network outputs
//   initial_state  (B, 5)     [x0, y0, ψ0, vx0, vy0] (data: no gradient)
//   plan           (B, F, 3)  [x, y, ψ]
//
//   v_t = max(0, |v0| + Σ_{s≤t} clamp(a_s, ±5)·dt)      ω_t = clamp(c_t, ±0.5)·v_t
//   ψ_t = fmod(ψ0 + Σ_{s≤t} ω_s·dt, 2π)                  x_t = x0 + Σ_{s≤t} v_s cos ψ_s·dt (y: sin)
// The clamps pass gradient only inside [low, high] (as torch.clamp); fmod passes it unchanged.
// Sums accumulate in double, as PyTorch's CPU cumsum does for float32.
#pragma once

#include "core/tensor/tensor.h"

namespace up::model {

struct RolloutLimits {
  float dt = 0.1f;
  float max_acceleration = 5.0f;  // m/s²
  float max_curvature = 0.5f;     // 1/m
};

struct RolloutCache {
  Tensor controls;   // (B, F, 2) the raw controls
  Tensor speed;      // (B, F)    v_t after the clamp at 0
  Tensor speed_raw;  // (B, F)    before it
  Tensor heading;    // (B, F)    ψ_t
};

Tensor rollout_forward(const Tensor& controls, const Tensor& initial_state, RolloutCache* cache,
                       const RolloutLimits& limits = {});
// dplan (B, F, 3) -> dcontrols (B, F, 2).
Tensor rollout_backward(const Tensor& dplan, const RolloutCache& cache, const RolloutLimits& limits = {});

}  // namespace up::model
