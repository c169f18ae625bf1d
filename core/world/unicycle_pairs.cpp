#include "core/world/unicycle_pairs.h"

#include "core/tensor/random.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace up {
namespace {

enum class SyntheticMotion { kStationary, kForward, kLeft, kRight };

// Cumulative shares of stationary, forward, left (right is the rest), paper Table 1.
constexpr std::array<double, 3> kWaymoShares = {138125.0 / 705341, (138125.0 + 325731) / 705341,
                                                (138125.0 + 325731 + 200120) / 705341};
constexpr std::array<double, 3> kLyftShares = {604197.0 / 2493369, (604197.0 + 1585591) / 2493369,
                                               (604197.0 + 1585591 + 219403) / 2493369};

SyntheticMotion draw_motion(Rng& rng, const std::array<double, 3>& shares) {
  const double u = rng.uniform();
  if (u < shares[0]) return SyntheticMotion::kStationary;
  if (u < shares[1]) return SyntheticMotion::kForward;
  return u < shares[2] ? SyntheticMotion::kLeft : SyntheticMotion::kRight;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

TrajectoryPair generate_synthetic_pair(const SyntheticPairConfig& config, int64_t index) {
  constexpr int kSteps = kHistorySteps + kFutureSteps, kNow = kHistorySteps - 1;
  constexpr double dt = kStepSeconds;
  Rng rng(config.seed, static_cast<uint64_t>(index));
  const bool waymo = index < std::llround(config.waymo_fraction * static_cast<double>(config.total_pairs));
  const SyntheticMotion motion = draw_motion(rng, waymo ? kWaymoShares : kLyftShares);

  // Speed and yaw-rate profiles: v(t) = v0 + a·t (≥ 0), ω(t) = ω_turn · smoothstep((t − t_turn) / ramp).
  double v0 = 0, acceleration = 0, turn_rate = 0, turn_start = 0, turn_ramp = 1;
  if (motion == SyntheticMotion::kStationary) {
    v0 = rng.uniform(0.0f, 0.3f);
  } else {
    v0 = motion == SyntheticMotion::kForward ? rng.uniform(1.0f, 25.0f) : rng.uniform(2.0f, 12.0f);
    acceleration = 0.8 * rng.normal();
  }
  if (motion == SyntheticMotion::kLeft || motion == SyntheticMotion::kRight) {
    turn_rate = (motion == SyntheticMotion::kLeft ? 1 : -1) * rng.uniform(0.12f, 0.5f);
    turn_start = rng.uniform(0.0f, 8.0f);
    turn_ramp = rng.uniform(0.5f, 3.0f);
  }
  std::array<double, kSteps> x{}, y{}, heading{}, speed{}, yaw_rate{};
  for (int t = 0; t < kSteps; ++t) {
    const double time = t * dt;
    speed[t] =
        std::max(0.0, v0 + acceleration * time) + (motion == SyntheticMotion::kStationary ? 0.0 : 0.02 * rng.normal());
    speed[t] = std::max(0.0, speed[t]);
    yaw_rate[t] = turn_rate * smoothstep((time - turn_start) / turn_ramp) + 0.003 * rng.normal();
    if (t + 1 < kSteps) {
      heading[t + 1] = heading[t] + yaw_rate[t] * dt;
      x[t + 1] = x[t] + speed[t] * std::cos(heading[t]) * dt;
      y[t + 1] = y[t] + speed[t] * std::sin(heading[t]) * dt;
    }
  }
  // To the agent's frame at t0 (step 19): translate, rotate by −ψ(t0).
  const double c = std::cos(heading[kNow]), s = std::sin(heading[kNow]);
  auto local = [&](int t) {
    const double dx = x[t] - x[kNow], dy = y[t] - y[kNow];
    return std::array<float, 3>{static_cast<float>(c * dx + s * dy), static_cast<float>(-s * dx + c * dy),
                                static_cast<float>(heading[t] - heading[kNow])};
  };
  TrajectoryPair pair;
  pair.source = waymo ? PairSource::kWaymo : PairSource::kLyft;
  for (int t = 0; t < kHistorySteps; ++t) {
    const std::array<float, 3> p = local(t);
    float* row = pair.history.data() + t * kHistoryFeatures;
    row[0] = p[0], row[1] = p[1], row[2] = p[2];
    row[3] = static_cast<float>(speed[t]), row[4] = static_cast<float>(yaw_rate[t]);
  }
  for (int t = 0; t < kFutureSteps; ++t) {
    const std::array<float, 3> p = local(kHistorySteps + t);
    std::copy(p.begin(), p.end(), pair.future.data() + t * kFutureFeatures);
  }
  return pair;
}

std::vector<TrajectoryPair> generate_synthetic_pairs(const SyntheticPairConfig& config) {
  std::vector<TrajectoryPair> pairs;
  pairs.reserve(config.total_pairs);
  for (int64_t i = 0; i < config.total_pairs; ++i) pairs.push_back(generate_synthetic_pair(config, i));
  return pairs;
}

}  // namespace up
