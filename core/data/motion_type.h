// The paper's four motion types (Fig. 1, Fig. 2, Table 1; ref/uniplanner.md §2) of a trajectory given
// as (x, y, ψ) poses at a fixed step. Both a history and a future are classified from their poses
// alone, so the two are judged the same way:
//   speed v_k = |p_k − p_{k−1}| / dt, yaw rate ω_k = wrap(ψ_k − ψ_{k−1}) / dt, curvature ω_k / max(v_k, 0.1)
//   Stationary  mean v < stationary_speed
//   Left        net heading change > turn_heading, or mean ω > turn_yaw_rate and mean κ > turn_curvature
//   Right       the same mirrored (negative)
//   Forward     otherwise
#pragma once

#include <array>
#include <span>
#include <string_view>

namespace up {

enum class MotionType : int { kStationary = 0, kForward = 1, kLeftTurn = 2, kRightTurn = 3 };
inline constexpr int kMotionTypes = 4;
inline constexpr std::array<MotionType, kMotionTypes> kAllMotionTypes = {MotionType::kStationary, MotionType::kForward,
                                                                         MotionType::kLeftTurn, MotionType::kRightTurn};

std::string_view motion_type_name(MotionType type);  // "Stationary", "Forward", "Left Turn", "Right Turn"

struct MotionThresholds {
  double stationary_speed = 0.5;  // m/s
  double turn_heading = 0.35;     // rad (≈ 20°)
  double turn_yaw_rate = 0.1;     // rad/s
  double turn_curvature = 0.01;   // 1/m
};

// poses: row-major (n, stride) with x, y, ψ in the first three columns, n ≥ 2.
MotionType classify_motion(std::span<const float> poses, int stride, double dt,
                           const MotionThresholds& thresholds = {});

}  // namespace up
