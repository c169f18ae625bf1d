#include "core/simulation/scenario/scenario_catalog.h"

#include "core/simulation/scenario/world_scenario.h"
#include "core/tensor/random.h"
#include "core/world/scenario_search.h"

#include <cstdio>

namespace up::sim {

const std::vector<std::string>& scenario_types() { return world::closed_loop_scenario_types(); }

Scenario make_scenario(const std::string& type, uint64_t seed) {
  const VehicleParameters ego;
  const world::FoundScenario found = world::find_closed_loop_scenario(type, seed, {ego.length(), ego.width});
  return scenario_from_world(found, scenario_name(type, seed), type, seed, ego);
}

std::string scenario_name(const std::string& type, uint64_t seed) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(seed));
  return type + "_" + hex;
}

uint64_t sample_seed(uint64_t split_seed, size_t type_index, int index) {
  return splitmix64(split_seed ^ splitmix64(type_index * 1000003u + static_cast<uint64_t>(index)));
}

}  // namespace up::sim
