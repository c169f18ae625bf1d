// THE feature builder: agents and map around an ego at t0 → the GameFormer Scene (core/data/scene.h).
// The synthetic world, dataset importers and the closed-loop simulator all call this one function,
// so a planner sees in simulation exactly what it saw in training (docs/architecture.md).
//
// Follows GameFormer-Planner's preprocessing (ref/gameformer.md §1.2): the frame is the ego rear axle
// at t0 (x forward); ego velocity/acceleration stay in the ego's per-frame body frame; neighbours
// are the 20 agents present at t0 closest to the ego, past frames before an agent appeared are
// filled with its nearest later state, missing future frames are zero; lanes (40 × 50), crosswalks
// (5 × 30) and route lanes (10 × 50) are the closest polylines within 60 m, each resampled to a
// fixed point count by linear interpolation over the vertex index (align_corners), headings from
// consecutive points with the last one repeated; lanes carry the traffic-light one-hot at t0.
// Choice: a yellow light is encoded as yellow (nuPlan never sets it; our signals have a yellow phase).
#pragma once

#include "core/data/scene.h"
#include "core/world/agent_track.h"

#include <span>

namespace up {

struct FeatureBuilderConfig {
  double map_radius = 60.0;            // m around the ego rear axle
  double rear_axle_to_center = 1.461;  // m; nuPlan's Pacifica: centre = rear axle + 1.461 m forward
};

struct SceneSource {
  const world::RoadMap* map = nullptr;
  std::span<const world::AgentTrack> tracks;  // every agent on one 10 Hz grid, the ego included
  int ego = 0;                                // index of the ego in tracks (its states are box centres)
  int t0 = 20;                                // current step; rows t0-20 .. t0 are the past
  double time_s = 0;                          // world time at t0 (traffic-light states)
  std::span<const int> route_roadblocks;      // roadblock ids of the ego's route
};

// Throws std::invalid_argument if the ego is not valid at t0 or an index is out of range.
// Future rows beyond the tracks' end (closed loop) are zero.
Scene build_scene(const SceneSource& source, const FeatureBuilderConfig& config = {});

}  // namespace up
