// The synthetic world of the closed-loop scenarios: the world that makes the training scenes
// (nuplan style: the same road layouts, limits, signals, crosswalks and traffic rules), simulated
// at its native 20 Hz and logged at 10 Hz for 25 s (2 s of history, 15 s simulated, 8 s so the
// last logged plan is full), on arms long enough that a fast vehicle stays on the map that long.
// No global offset and no observation noise: a closed-loop log is the simulator's ground truth.
#pragma once

#include "core/world/agent_track.h"
#include "core/world/road_builder.h"

#include <cstdint>
#include <vector>

namespace up::world {

constexpr int kClosedLoopHistoryFrames = 20;    // frames before t0
constexpr int kClosedLoopSimulatedSteps = 150;  // 15 s at 10 Hz
constexpr int kClosedLoopFrames = 251;          // history + t0 + 15 s + 8 s
constexpr double kClosedLoopArmLength = 320.0;  // m (the training worlds' nuplan arms are 160 m)

struct ClosedLoopWorld {
  RoadLayoutConfig layout;  // as drawn (lane width, junction radius, limit)
  WorldLog log;             // kClosedLoopFrames frames at 10 Hz; log.ego is not set
};

// World `index` of `seed`: Rng(seed, index), so any world can be made alone.
ClosedLoopWorld generate_closed_loop_world(uint64_t seed, uint64_t index);

// The lanes a track follows from `frame` on as one successor-linked chain, continued to the map's
// end: at each lane end the successor in the next roadblock the track visits, else the straight
// one, else the first. A lane change keeps the chain in the lane the track was in at `frame`
// (reactive agents and route followers do not change lanes). Empty when the track is off-lane then.
std::vector<int> lane_chain(const RoadMap& map, const AgentTrack& track, int frame);

}  // namespace up::world
