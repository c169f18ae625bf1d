#include "core/simulation/planners/planner_observation.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace up::sim {
namespace {

world::AgentType world_type(AgentType type) {
  switch (type) {
    case AgentType::kPedestrian: return world::AgentType::kPedestrian;
    case AgentType::kBicycle: return world::AgentType::kBicycle;
    default:
      return world::AgentType::kVehicle;  // the builder has no static class; nuPlan encodes vehicle/ped/bicycle only
  }
}

}  // namespace

ObservationBuilder::ObservationBuilder(const Scenario& scenario, const VehicleParameters& vehicle)
    : map_(&scenario.map.world()), vehicle_(vehicle) {
  for (int id : scenario.route_lanes) {
    const int block = scenario.map.lane(id).roadblock;
    if (std::find(route_roadblocks_.begin(), route_roadblocks_.end(), block) == route_roadblocks_.end())
      route_roadblocks_.push_back(block);
  }
}

Scene ObservationBuilder::build(const PlannerInput& input, std::span<const SimulationFrame> future) {
  const int past = kScenePastFrames;  // 21 frames, the last one is now
  const int first = static_cast<int>(input.history.size()) - past;
  if (first < 0)
    throw std::invalid_argument("ObservationBuilder: " + std::to_string(input.history.size()) +
                                " frames of history, the feature builder needs " + std::to_string(past));
  const double dt = input.scenario.dt;
  // Tracks (ego first), one state per past frame and per future frame given.
  std::vector<world::AgentTrack> tracks(1);
  tracks[0].length = vehicle_.length();
  tracks[0].width = vehicle_.width;
  std::map<int, size_t> slot;  // agent id -> track index
  const int frames = past + static_cast<int>(std::min<size_t>(future.size(), kSceneFutureSteps));
  for (int k = 0; k < frames; ++k) {
    const SimulationFrame& frame =
        k < past ? input.history[static_cast<size_t>(first + k)] : future[static_cast<size_t>(k - past)];
    const Pose c = center_pose(frame.ego.rear_axle, vehicle_);
    const double cos_h = std::cos(c.heading), sin_h = std::sin(c.heading);
    world::AgentState ego{c.x,
                          c.y,
                          c.heading,
                          frame.ego.velocity * cos_h,
                          frame.ego.velocity * sin_h,
                          frame.ego.acceleration * cos_h,
                          frame.ego.acceleration * sin_h,
                          frame.ego.yaw_rate,
                          true};
    tracks[0].states.push_back(ego);
    for (const ObservedAgent& a : frame.agents) {
      if (k >= past && !slot.contains(a.id)) continue;  // appears after now: not in the scene
      auto [it, inserted] = slot.try_emplace(a.id, tracks.size());
      if (inserted) {
        world::AgentTrack t;
        t.id = a.id;
        t.type = world_type(a.type);
        t.length = a.box.length;
        t.width = a.box.width;
        t.states.resize(static_cast<size_t>(frames));
        tracks.push_back(std::move(t));
      }
      tracks[it->second].states[static_cast<size_t>(k)] = {
          a.box.center.x, a.box.center.y, a.box.center.heading, a.velocity.x, a.velocity.y, 0.0, 0.0, 0.0, true};
    }
    if (tracks[0].states.size() != static_cast<size_t>(k + 1)) throw std::logic_error("ObservationBuilder: ego track");
  }
  // Agents' yaw rates by finite differences, as a perception log would give them.
  for (size_t i = 1; i < tracks.size(); ++i)
    for (int k = 1; k < frames; ++k) {
      world::AgentState& s = tracks[i].states[static_cast<size_t>(k)];
      const world::AgentState& before = tracks[i].states[static_cast<size_t>(k - 1)];
      if (s.valid && before.valid) s.yaw_rate = wrap_angle(s.heading - before.heading) / dt;
    }
  SceneSource source;
  source.map = map_;
  source.tracks = tracks;
  source.ego = 0;
  source.t0 = past - 1;
  source.time_s = input.scenario.start_time_s + input.frame * dt;
  source.route_roadblocks = route_roadblocks_;
  Scene scene = build_scene(source);
  scene.map_name = "synthetic_closed_loop";
  scene.token = input.scenario.name;
  return scene;
}

}  // namespace up::sim
