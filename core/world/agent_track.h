// Agents' tracks over time, in world coordinates: what a driving log holds and what the feature
// builder and the pair extractor read. One state per time step of the log's grid; a state with
// valid == false means the agent was not observed at that step.
#pragma once

#include "core/world/road_map.h"

#include <vector>

namespace up::world {

enum class AgentType : int { kVehicle = 0, kPedestrian = 1, kBicycle = 2 };

struct AgentState {
  double x = 0, y = 0;    // box centre, world metres
  double heading = 0;     // rad, counter-clockwise from world +x
  double vx = 0, vy = 0;  // world-frame velocity, m/s
  double ax = 0, ay = 0;  // world-frame acceleration, m/s²
  double yaw_rate = 0;    // rad/s
  bool valid = false;
};

struct AgentTrack {
  int id = 0;
  AgentType type = AgentType::kVehicle;
  double length = 4.5, width = 1.9;  // m
  std::vector<AgentState> states;    // one per log step
  std::vector<int> lanes;            // lane id per step (-1 off-lane or invalid); vehicles only

  bool valid_over(int first, int last) const;  // every step in [first, last] valid
};

// A recorded world: map, tracks on a fixed time grid, and which track is the ego.
struct WorldLog {
  RoadMap map;
  std::vector<AgentTrack> tracks;
  int ego = -1;             // index into tracks, -1 if none
  double dt = 0.1;          // s between steps
  double start_time_s = 0;  // world time of step 0 (signals are functions of world time)
  int steps() const { return tracks.empty() ? 0 : static_cast<int>(tracks.front().states.size()); }
};

// Whether `track` can be an ego: a vehicle of at most 6 m (no truck, no bicycle) on lanes over the
// whole log (never off-lane, so never parked).
bool can_be_ego(const WorldLog& log, const AgentTrack& track);

// Keeps every `factor`-th step (factor ≥ 1), e.g. 2 for 20 Hz → 10 Hz, as nuPlan's subsampling does.
void downsample(WorldLog& log, int factor);
// Fills vx, vy, ax, ay, yaw_rate from positions/headings by central differences (one-sided at the
// ends of each valid run), as a perception log would; speed comes from the given velocities.
void derive_motion(AgentTrack& track, double dt);

}  // namespace up::world
