// Motion features of a (20, 5) history (ref/uniplanner.md §6, paper Algorithm 1 "Feature Extraction").
//
//   F = [ā, v̄, κ̄, ω̄, ᾱ]   mean acceleration (m/s²), speed (m/s), curvature (1/m),
//                          yaw rate (rad/s), angular acceleration (rad/s²)
//
// From the history's v and ω columns at dt = 0.1 s:
//   a_t = (v_{t+1} − v_t) / dt, clipped to ±a_max, t = 0..18      -> ā = mean of the 19 values
//   κ_t = ω_t / max(v_t, v_floor), clipped to ±κ_max, t = 0..19    -> κ̄ = mean of the 20 values
//   α_t = (ω_{t+1} − ω_t) / dt, t = 0..18                          -> ᾱ = mean of the 19 values
//   v̄, ω̄ = means of the 20 values
// Arithmetic is in double, summed in step order, so the result is the same on every rank.
#pragma once

#include "core/data/trajectory_pair.h"
#include "core/tensor/tensor.h"

#include <array>

namespace up {

inline constexpr int kMotionFeatures = 5;  // ā, v̄, κ̄, ω̄, ᾱ
using MotionFeatures = std::array<float, kMotionFeatures>;

struct MotionFeatureConfig {
  double step_seconds = kStepSeconds;
  double max_acceleration = 5.0;         // a_max, m/s²
  double max_curvature = 0.5;            // κ_max, 1/m
  double min_speed_for_curvature = 0.1;  // v_floor in κ = ω / max(v, v_floor), m/s
};

// history: 100 floats, the (20, 5) row-major block of one pair.
MotionFeatures compute_motion_features(const float* history, const MotionFeatureConfig& config);

// histories (N, 20, 5) -> features (N, 5).
Tensor compute_motion_features(const Tensor& histories, const MotionFeatureConfig& config);

}  // namespace up
