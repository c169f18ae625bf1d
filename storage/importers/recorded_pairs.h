// Trajectory pairs from recorded tracks (ref/uniplanner.md §1): every vehicle track (the ego
// included) cut at every t0 = 19, 19 + stride, ... with t0 + 80 inside the log. A window needs
// all 100 steps (t0-19 .. t0+80) valid and on the 10 Hz grid (each step 0.1 s ± tolerance, since
// real steps are 0.10002 s in Waymo and 99.3–100.3 ms in Lyft); other windows are skipped and
// counted by reason. Everything is in the agent's frame at t0 (x forward, y left):
//   history row k (t0-19+k):  x, y, ψ - ψ(t0) wrapped to [-π, π), v = |(vx, vy)|,
//                             ω = wrap(ψ_k - ψ_{k-1}) / (t_k - t_{k-1}) (backward difference; for
//                             the first row a forward difference unless step t0-20 is valid and on grid)
//   future row k (t0+1+k):    x, y, ψ - ψ(t0)
// Output order is the input order (logs, tracks, t0), so imports are deterministic.
#pragma once

#include "core/data/trajectory_pair.h"
#include "storage/importers/recorded_log.h"

#include <cstdint>
#include <string>
#include <vector>

namespace up::storage {

struct PairExtractionOptions {
  int stride = 1;                  // steps between consecutive t0 of one track
  double step_tolerance_s = 0.01;  // allowed |Δt - 0.1 s| of every step inside a window
};

struct PairCounts {
  int64_t tracks = 0;              // all tracks seen
  int64_t non_vehicle_tracks = 0;  // pedestrians, cyclists, others: no pairs by definition
  int64_t short_tracks = 0;        // vehicle tracks of a log shorter than 100 steps
  int64_t windows = 0;             // candidate windows on the remaining vehicle tracks
  int64_t pairs = 0;
  int64_t skipped_invalid = 0;   // a window with an invalid (unobserved) step
  int64_t skipped_off_grid = 0;  // a window with a step off the 10 Hz grid

  void add(const PairCounts& other);
  std::string summary() const;  // one line, every count named
};

void extract_recorded_pairs(const RecordedLog& log, PairSource source, const PairExtractionOptions& options,
                            std::vector<TrajectoryPair>& pairs, PairCounts& counts);

// One window's pair (t0 must have 19 steps before it and 80 after; all valid). Exposed for tests.
TrajectoryPair recorded_pair_at(const RecordedLog& log, const RecordedTrack& track, int t0, PairSource source,
                                double step_tolerance_s);

}  // namespace up::storage
