#include "storage/importers/recorded_pairs.h"

#include "core/geometry/angle.h"
#include "core/world/polyline.h"

#include <cmath>

namespace up::storage {
namespace {

constexpr int kWindowSteps = kHistorySteps + kFutureSteps;  // 100

bool on_grid(const std::vector<double>& t, int k, double tolerance) {  // step k-1 -> k
  return std::abs(t[static_cast<size_t>(k)] - t[static_cast<size_t>(k - 1)] - kStepSeconds) <= tolerance;
}

bool window_valid(const RecordedTrack& track, int first, int last) {
  for (int k = first; k <= last; ++k)
    if (!track.states[static_cast<size_t>(k)].valid) return false;
  return true;
}

bool window_on_grid(const std::vector<double>& t, int first, int last, double tolerance) {
  for (int k = first + 1; k <= last; ++k)
    if (!on_grid(t, k, tolerance)) return false;
  return true;
}

double yaw_rate(const RecordedLog& log, const RecordedTrack& track, int k, bool backward) {
  const int a = backward ? k - 1 : k, b = a + 1;
  const auto& s = track.states;
  const double dt = log.timestamps_s[static_cast<size_t>(b)] - log.timestamps_s[static_cast<size_t>(a)];
  return wrap_angle(s[static_cast<size_t>(b)].heading - s[static_cast<size_t>(a)].heading) / dt;
}

}  // namespace

void PairCounts::add(const PairCounts& o) {
  tracks += o.tracks;
  non_vehicle_tracks += o.non_vehicle_tracks;
  short_tracks += o.short_tracks;
  windows += o.windows;
  pairs += o.pairs;
  skipped_invalid += o.skipped_invalid;
  skipped_off_grid += o.skipped_off_grid;
}

std::string PairCounts::summary() const {
  return std::to_string(tracks) + " tracks (" + std::to_string(non_vehicle_tracks) + " not vehicles, " +
         std::to_string(short_tracks) + " vehicles in logs shorter than " + std::to_string(kWindowSteps) + " steps), " +
         std::to_string(windows) + " windows -> " + std::to_string(pairs) + " pairs; skipped " +
         std::to_string(skipped_invalid) + " with an invalid step, " + std::to_string(skipped_off_grid) +
         " off the 10 Hz grid";
}

TrajectoryPair recorded_pair_at(const RecordedLog& log, const RecordedTrack& track, int t0, PairSource source,
                                double step_tolerance_s) {
  const RecordedState& o = track.states[static_cast<size_t>(t0)];
  const double c = std::cos(o.heading), s = std::sin(o.heading);
  auto local = [&](const RecordedState& a, float* row) {
    row[0] = static_cast<float>(c * (a.x - o.x) + s * (a.y - o.y));
    row[1] = static_cast<float>(-s * (a.x - o.x) + c * (a.y - o.y));
    row[2] = static_cast<float>(wrap_angle(a.heading - o.heading));
  };
  TrajectoryPair p;
  p.source = source;
  const int first = t0 - kHistorySteps + 1;
  for (int k = 0; k < kHistorySteps; ++k) {
    const int step = first + k;
    const RecordedState& a = track.states[static_cast<size_t>(step)];
    float* row = p.history.data() + k * kHistoryFeatures;  // (x, y, ψ, v, ω)
    local(a, row);
    row[3] = static_cast<float>(std::hypot(a.vx, a.vy));
    const bool backward = k > 0 || (step > 0 && track.states[static_cast<size_t>(step - 1)].valid &&
                                    on_grid(log.timestamps_s, step, step_tolerance_s));
    row[4] = static_cast<float>(yaw_rate(log, track, step, backward));
  }
  for (int k = 0; k < kFutureSteps; ++k)
    local(track.states[static_cast<size_t>(t0 + 1 + k)], p.future.data() + k * kFutureFeatures);
  return p;
}

void extract_recorded_pairs(const RecordedLog& log, PairSource source, const PairExtractionOptions& options,
                            std::vector<TrajectoryPair>& pairs, PairCounts& counts) {
  const int steps = static_cast<int>(log.timestamps_s.size());
  for (const RecordedTrack& track : log.tracks) {
    ++counts.tracks;
    if (track.type != RecordedAgentType::kVehicle) {
      ++counts.non_vehicle_tracks;
      continue;
    }
    if (steps < kWindowSteps) {
      ++counts.short_tracks;
      continue;
    }
    for (int t0 = kHistorySteps - 1; t0 + kFutureSteps < steps; t0 += options.stride) {
      ++counts.windows;
      const int first = t0 - kHistorySteps + 1, last = t0 + kFutureSteps;
      if (!window_valid(track, first, last)) {
        ++counts.skipped_invalid;
      } else if (!window_on_grid(log.timestamps_s, first, last, options.step_tolerance_s)) {
        ++counts.skipped_off_grid;
      } else {
        pairs.push_back(recorded_pair_at(log, track, t0, source, options.step_tolerance_s));
        ++counts.pairs;
      }
    }
  }
}

}  // namespace up::storage
