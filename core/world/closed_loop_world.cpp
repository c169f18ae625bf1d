#include "core/world/closed_loop_world.h"

#include "core/world/synthetic_dataset.h"

#include <algorithm>
#include <cmath>

namespace up::world {

ClosedLoopWorld generate_closed_loop_world(uint64_t seed, uint64_t index) {
  const StyleProfile profile = style_profile(DatasetStyle::kNuplan);
  Rng rng(seed, index);
  ClosedLoopWorld world;
  world.layout = draw_layout(profile, rng);
  world.layout.arm_length = kClosedLoopArmLength;
  TrafficConfig traffic = profile.traffic;
  const double seconds = (kClosedLoopFrames - 1) * 0.1;
  traffic.steps = static_cast<int>(std::lround(seconds / traffic.dt)) + 1;
  // The same density per metre of lane as the training worlds on their shorter arms.
  traffic.vehicles = static_cast<int>(std::lround(traffic.vehicles * kClosedLoopArmLength / profile.arm_length));
  world.log = simulate_traffic(build_road_map(world.layout, rng), traffic, rng);
  return world;
}

namespace {

int next_lane(const RoadMap& map, int lane, const std::vector<int>& roadblocks, size_t& visited) {
  const Lane& here = map.lanes[static_cast<size_t>(lane)];
  if (here.successors.empty()) return -1;
  while (visited < roadblocks.size() && roadblocks[visited] == here.roadblock) ++visited;
  if (visited < roadblocks.size())
    for (int next : here.successors)
      if (map.lanes[static_cast<size_t>(next)].roadblock == roadblocks[visited]) return next;
  for (int next : here.successors)
    if (map.lanes[static_cast<size_t>(next)].turn == Lane::Turn::kStraight) return next;
  return here.successors.front();
}

}  // namespace

std::vector<int> lane_chain(const RoadMap& map, const AgentTrack& track, int frame) {
  if (frame < 0 || frame >= static_cast<int>(track.lanes.size()) || track.lanes[static_cast<size_t>(frame)] < 0)
    return {};
  std::vector<int> roadblocks;  // the roadblocks the track visits from `frame` on, in order
  for (size_t f = static_cast<size_t>(frame); f < track.lanes.size(); ++f) {
    if (track.lanes[f] < 0) continue;
    const int block = map.lanes[static_cast<size_t>(track.lanes[f])].roadblock;
    if (roadblocks.empty() || roadblocks.back() != block) roadblocks.push_back(block);
  }
  std::vector<int> chain{track.lanes[static_cast<size_t>(frame)]};
  size_t visited = 0;
  for (size_t guard = 0; guard < map.lanes.size(); ++guard) {
    const int next = next_lane(map, chain.back(), roadblocks, visited);
    if (next < 0 || std::find(chain.begin(), chain.end(), next) != chain.end()) break;
    chain.push_back(next);
  }
  return chain;
}

}  // namespace up::world
