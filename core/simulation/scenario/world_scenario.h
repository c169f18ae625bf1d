// A closed-loop Scenario from a log of the synthetic world (core/world/scenario_search.h): the
// world's map (lane strips of the layout's width), the found vehicle's drive as the expert (the
// Pacifica's rear axle at the logged box centre), every other track as an agent (a parked car is
// a static object; vehicles get their lane chain from t0 for IDM), the expert's lane chain as the
// route, and each frame's signal states.
#pragma once

#include "core/simulation/scenario/scenario.h"
#include "core/world/scenario_search.h"

namespace up::sim {

Scenario scenario_from_world(const world::FoundScenario& found, const std::string& name, const std::string& type,
                             uint64_t seed, const VehicleParameters& ego_vehicle = {});

}  // namespace up::sim
