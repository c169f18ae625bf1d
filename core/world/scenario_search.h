// Closed-loop scenarios found in the synthetic world's logs: for a nuPlan scenario type, worlds
// are generated (generate_closed_loop_world) until one holds a vehicle whose logged drive is in
// that situation; it becomes the ego (the expert) and every other track an agent. 13 of nuPlan's
// 14 challenge types (traversing_pickup_dropoff: the world has no pickup areas). The situation is
// judged on the logged ego around t0 = frame 20 (thresholds: closed_loop.md).
#pragma once

#include "core/world/closed_loop_world.h"

#include <string>
#include <vector>

namespace up::world {

const std::vector<std::string>& closed_loop_scenario_types();  // 13 names, nuPlan spelling

struct FoundScenario {
  ClosedLoopWorld world;         // world.log.ego = the expert's track
  std::vector<int> route_lanes;  // the expert's lanes from frame 0, successor-linked, to the map's end
};

// The simulated ego's box (the closed-loop simulator's vehicle) centred where the logged one was.
struct EgoFootprint {
  double length = 5.2, width = 2.3;  // m
};

// The scenario of `type` for `seed` (same arguments -> identical scenario): the ego is a vehicle in
// that situation whose footprint overlaps no other track from t0 to the last simulated frame (the
// world's logs can hold contacts, e.g. a truck's tail in a junction; an expert never crashes).
// Throws naming the type and seed when no world in the search budget has it, or the type is unknown.
FoundScenario find_closed_loop_scenario(const std::string& type, uint64_t seed, const EgoFootprint& footprint);

}  // namespace up::world
