// The learned planner's observation: the simulator's frames turned into the GameFormer Scene by
// THE feature builder (core/world/feature_builder.h) that makes the training scenes, so a planner sees in
// simulation exactly what it saw in training: the scenario's map IS the world map the training
// scenes are built on, with its own signals at the log's world time. This class only turns the
// simulator's frames into the feature builder's tracks; it computes no feature.
#pragma once

#include "core/simulation/scenario/simulation_log.h"
#include "core/world/feature_builder.h"
#include "core/world/road_map.h"

#include <span>
#include <vector>

namespace up::sim {

class ObservationBuilder {
 public:
  // Keeps a reference to the scenario's map: the scenario must outlive the builder's use.
  explicit ObservationBuilder(const Scenario& scenario, const VehicleParameters& vehicle = {});

  // The Scene at input.now(): the last 21 frames as the past (frames before t0 come from the log).
  // `future` (the frames after now, at most 80 used) fills the ego and neighbour future rows — the
  // training label of a logged scene (expert_scenes.h); empty in closed loop, so the rows are zero.
  Scene build(const PlannerInput& input, std::span<const SimulationFrame> future = {});

 private:
  const world::RoadMap* map_;
  std::vector<int> route_roadblocks_;
  VehicleParameters vehicle_;
};

}  // namespace up::sim
