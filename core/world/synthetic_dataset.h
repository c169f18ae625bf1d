// The embedded synthetic datasets: item `index` of a (style, seed) dataset is generated from its
// own random stream Rng(seed, index), so any item can be produced alone, in any order, on any
// rank, and the same seed always gives the same bytes.
//
//   generate_world  a recorded world at 10 Hz (native logs are resampled), in global coordinates
//                   with the style's offset and observation noise applied
//   generate_scene  a GameFormer Scene from the world: ego = a vehicle present over the whole
//                   window, t0 = step 20, route = the roadblocks the ego drives through
//   extract_pairs   every vehicle track with 100 valid steps gives (20, 5)/(80, 3) pairs in its
//                   own frame, one per window start every `stride` steps
#pragma once

#include "core/data/scene.h"
#include "core/data/trajectory_pair.h"
#include "core/world/dataset_style.h"

#include <vector>

namespace up::world {

// The road layout of one world of the style (layout, lanes, limit, junction size, signals, crosswalk).
RoadLayoutConfig draw_layout(const StyleProfile& profile, Rng& rng);
WorldLog generate_world(DatasetStyle style, uint64_t seed, uint64_t index);
Scene generate_scene(DatasetStyle style, uint64_t seed, uint64_t index);

// Pairs from one agent track at 10 Hz: windows [t0-19, t0+80] fully valid, t0 += stride.
std::vector<TrajectoryPair> extract_pairs(const AgentTrack& track, PairSource source, int stride);
std::vector<TrajectoryPair> generate_pairs(DatasetStyle style, uint64_t seed, uint64_t index);

}  // namespace up::world
