// One auxiliary training pair (ref/uniplanner.md §1): an agent's track cut at t0, in that agent's
// frame at t0 (x forward, y left, ψ counter-clockwise relative to the heading at t0), at 10 Hz.
//
//   history (20, 5)  rows t0-19 .. t0 (t0 included), columns (x, y, ψ, v, ω); v in m/s, ω in rad/s
//   future  (80, 3)  rows t0+1 .. t0+80, columns (x, y, ψ)
//
// Batches of pairs are (N, 20, 5) / (N, 80, 3) tensors; the .npz form has keys history, future
// and source (N,) holding PairSource values.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace up {

inline constexpr int kHistorySteps = 20;
inline constexpr int kHistoryFeatures = 5;  // x, y, ψ, v, ω
inline constexpr int kFutureSteps = 80;
inline constexpr int kFutureFeatures = 3;    // x, y, ψ
inline constexpr float kStepSeconds = 0.1f;  // 10 Hz after resampling

enum class PairSource : int32_t { kUnknown = 0, kNuplan = 1, kWaymo = 2, kLyft = 3 };

std::string_view pair_source_name(PairSource source);     // "unknown", "nuplan", "waymo", "lyft"
PairSource pair_source_from_name(std::string_view name);  // throws std::invalid_argument

struct TrajectoryPair {
  std::array<float, kHistorySteps * kHistoryFeatures> history{};  // (20, 5) row-major
  std::array<float, kFutureSteps * kFutureFeatures> future{};     // (80, 3) row-major
  PairSource source = PairSource::kUnknown;

  float history_at(int step, int feature) const { return history[step * kHistoryFeatures + feature]; }
  float future_at(int step, int feature) const { return future[step * kFutureFeatures + feature]; }
};

}  // namespace up
