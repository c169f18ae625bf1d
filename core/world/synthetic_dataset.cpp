#include "core/world/synthetic_dataset.h"

#include "core/data/motion_type.h"
#include "core/geometry/angle.h"
#include "core/world/feature_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace up::world {
namespace {

constexpr int kPairWindow = kHistorySteps + kFutureSteps;  // 100 steps
constexpr int kPairStride = 10;                            // one pair per second of track
constexpr uint64_t kMaxEgoAttempts = 100;
constexpr double kNoiseCorrelation = 0.95;

// A vehicle on a lane over the whole log, preferring ones that drive through a junction.
int choose_ego(const WorldLog& log, Rng& rng) {
  std::vector<std::pair<int, double>> candidates;
  double total = 0;
  for (size_t i = 0; i < log.tracks.size(); ++i) {
    const AgentTrack& t = log.tracks[i];
    if (!can_be_ego(log, t)) continue;
    const bool turns = std::any_of(t.lanes.begin(), t.lanes.end(),
                                   [&](int lane) { return log.map.lanes[static_cast<size_t>(lane)].is_connector; });
    const double weight = turns ? 6.0 : 1.0;
    candidates.push_back({static_cast<int>(i), weight});
    total += weight;
  }
  double pick = rng.uniform() * total;
  for (const auto& [index, weight] : candidates) {
    pick -= weight;
    if (pick <= 0) return index;
  }
  return candidates.empty() ? -1 : candidates.back().first;
}

// An approximately standard normal from one 64-bit draw: the sum of its four 16-bit quarters
// (Irwin-Hall, n = 4), centred and scaled to unit variance, tails cut at ±3.46σ. Tracker jitter
// needs no exact tails, and this is ~10× cheaper than Box-Muller on the generator's hottest loop.
double jitter_normal(Rng& rng) {
  constexpr double kSqrt3 = 1.7320508075688772;
  const uint64_t x = rng.next_u64();
  const double sum = static_cast<double>((x & 0xFFFF) + ((x >> 16) & 0xFFFF) + ((x >> 32) & 0xFFFF) + (x >> 48));
  return (sum / 65536.0 - 2.0) * kSqrt3;
}

void apply_offset_and_noise(WorldLog& log, const StyleProfile& p, Rng& rng) {
  const Vec2 offset =
      p.global_offset + p.global_offset_spread * Vec2(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f));
  translate_map(log.map, offset);
  // Tracker-like noise: AR(1) in time (ρ = kNoiseCorrelation) with stationary σ from the style, so
  // a parked car jitters by centimetres instead of appearing to move.
  const double innovation = std::sqrt(1.0 - kNoiseCorrelation * kNoiseCorrelation);
  for (size_t i = 0; i < log.tracks.size(); ++i) {
    const bool noisy = static_cast<int>(i) != log.ego;  // the ego's own localisation is precise
    double nx = p.position_noise * jitter_normal(rng), ny = p.position_noise * jitter_normal(rng),
           nh = p.heading_noise * jitter_normal(rng);
    for (AgentState& s : log.tracks[i].states) {
      s.x += offset.x();
      s.y += offset.y();
      if (!noisy || !s.valid) continue;
      nx = kNoiseCorrelation * nx + innovation * p.position_noise * jitter_normal(rng);
      ny = kNoiseCorrelation * ny + innovation * p.position_noise * jitter_normal(rng);
      nh = kNoiseCorrelation * nh + innovation * p.heading_noise * jitter_normal(rng);
      s.x += nx;
      s.y += ny;
      s.heading = wrap_angle(s.heading + nh);
    }
    derive_motion(log.tracks[i], log.dt);
  }
}

bool is_turn(MotionType type) { return type == MotionType::kLeftTurn || type == MotionType::kRightTurn; }

// Whether the pair's history is a turn (ref/uniplanner.md §2 thresholds; Fig. 1 counts histories).
bool turns(const TrajectoryPair& pair) {
  return is_turn(classify_motion(pair.history, kHistoryFeatures, kStepSeconds));
}

}  // namespace

RoadLayoutConfig draw_layout(const StyleProfile& p, Rng& rng) {
  RoadLayoutConfig c;
  const double pick = rng.uniform() * (p.layout_weights[0] + p.layout_weights[1] + p.layout_weights[2]);
  c.layout = pick < p.layout_weights[0]                         ? Layout::kStraightRoad
             : pick < p.layout_weights[0] + p.layout_weights[1] ? Layout::kThreeWay
                                                                : Layout::kFourWay;
  c.lanes_per_direction =
      p.min_lanes + static_cast<int>(rng.below(static_cast<uint64_t>(p.max_lanes - p.min_lanes + 1)));
  c.speed_limit = rng.uniform(static_cast<float>(p.speed_limit_low), static_cast<float>(p.speed_limit_high));
  c.arm_length = p.arm_length;
  c.junction_radius =
      rng.uniform(static_cast<float>(p.junction_radius_low), static_cast<float>(p.junction_radius_high));
  c.signalized = rng.uniform() < 0.85;
  c.mid_block_crosswalk = rng.uniform() < 0.5;
  return c;
}

WorldLog generate_world(DatasetStyle style, uint64_t seed, uint64_t index) {
  const StyleProfile profile = style_profile(style);
  Rng rng(seed, index);
  WorldLog log = simulate_traffic(build_road_map(draw_layout(profile, rng), rng), profile.traffic, rng);
  log.ego = choose_ego(log, rng);
  apply_offset_and_noise(log, profile, rng);
  return log;
}

Scene generate_scene(DatasetStyle style, uint64_t seed, uint64_t index) {
  // A world without a usable ego (rare: a nearly empty road) is replaced by the next attempt.
  for (uint64_t attempt = 0; attempt < kMaxEgoAttempts; ++attempt) {
    const WorldLog log = generate_world(style, seed, index + (attempt << 40));
    if (log.ego < 0 || log.steps() < kScenePastFrames + kSceneFutureSteps) continue;
    std::vector<int> route;
    for (int lane : log.tracks[static_cast<size_t>(log.ego)].lanes) {
      const int block = log.map.lanes[static_cast<size_t>(lane)].roadblock;
      if (std::find(route.begin(), route.end(), block) == route.end()) route.push_back(block);
    }
    const int t0 = kScenePastFrames - 1;
    SceneSource source{&log.map, log.tracks, log.ego, t0, log.start_time_s + t0 * log.dt, route};
    Scene scene = build_scene(source);
    char token[17];
    std::snprintf(token, sizeof token, "%016llx",
                  static_cast<unsigned long long>(splitmix64(seed * 0x9E3779B97F4A7C15ULL + index)));
    scene.token = token;
    scene.map_name = "synthetic_" + std::string(pair_source_name(pair_source_of(style)));
    return scene;
  }
  throw std::runtime_error("generate_scene: no world with an ego vehicle in " + std::to_string(kMaxEgoAttempts) +
                           " attempts for item " + std::to_string(index));
}

std::vector<TrajectoryPair> extract_pairs(const AgentTrack& track, PairSource source, int stride) {
  std::vector<TrajectoryPair> pairs;
  const int n = static_cast<int>(track.states.size());
  for (int t0 = kHistorySteps - 1; t0 + kFutureSteps < n; t0 += stride) {
    if (!track.valid_over(t0 - kHistorySteps + 1, t0 + kFutureSteps)) continue;
    const AgentState& o = track.states[static_cast<size_t>(t0)];
    const double c = std::cos(o.heading), s = std::sin(o.heading);
    auto local = [&](const AgentState& a, float* row) {
      row[0] = static_cast<float>(c * (a.x - o.x) + s * (a.y - o.y));
      row[1] = static_cast<float>(-s * (a.x - o.x) + c * (a.y - o.y));
      row[2] = static_cast<float>(wrap_angle(a.heading - o.heading));
    };
    TrajectoryPair p;
    p.source = source;
    for (int k = 0; k < kHistorySteps; ++k) {
      const AgentState& a = track.states[static_cast<size_t>(t0 - kHistorySteps + 1 + k)];
      float* row = p.history.data() + k * kHistoryFeatures;
      local(a, row);
      row[3] = static_cast<float>(std::hypot(a.vx, a.vy));
      row[4] = static_cast<float>(a.yaw_rate);
    }
    for (int k = 0; k < kFutureSteps; ++k)
      local(track.states[static_cast<size_t>(t0 + 1 + k)], p.future.data() + k * kFutureFeatures);
    pairs.push_back(p);
  }
  return pairs;
}

std::vector<TrajectoryPair> generate_pairs(DatasetStyle style, uint64_t seed, uint64_t index) {
  const StyleProfile profile = style_profile(style);
  const WorldLog log = generate_world(style, seed, index);
  const uint64_t curation_seed = splitmix64(seed ^ splitmix64(index));
  uint64_t candidate = 0;
  std::vector<TrajectoryPair> pairs;
  for (const AgentTrack& track : log.tracks) {
    if (track.type != AgentType::kVehicle || track.states.size() < static_cast<size_t>(kPairWindow)) continue;
    for (const TrajectoryPair& pair : extract_pairs(track, pair_source_of(style), kPairStride))
      if (turns(pair) || counter_uniform(curation_seed, candidate++) < profile.keep_straight_pairs)
        pairs.push_back(pair);
  }
  return pairs;
}

}  // namespace up::world
