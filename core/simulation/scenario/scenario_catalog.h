// The closed-loop scenario types and the seeded sample behind each split. The scenarios are found
// in the synthetic world's logs (core/world/scenario_search.h): 13 of nuPlan's 14 challenge types
// (traversing_pickup_dropoff cannot be expressed: the world has no pickup areas).
#pragma once

#include "core/simulation/scenario/scenario.h"

#include <cstdint>
#include <string>
#include <vector>

namespace up::sim {

const std::vector<std::string>& scenario_types();  // 13 names, nuPlan spelling

// One scenario of `type` from `seed` (same arguments -> identical scenario).
Scenario make_scenario(const std::string& type, uint64_t seed);

// "<type>_<seed as 16 hex digits>": the name make_scenario gives.
std::string scenario_name(const std::string& type, uint64_t seed);

// The seed of the index-th scenario of type number type_index in a split seeded with split_seed.
uint64_t sample_seed(uint64_t split_seed, size_t type_index, int index);

}  // namespace up::sim
