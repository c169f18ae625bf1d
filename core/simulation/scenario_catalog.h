// The closed-loop scenario types, modelled on nuPlan's 14 challenge types where the synthetic
// intersection world can express them (traversing_pickup_dropoff cannot: the map has no pickup
// areas), and the seeded sample behind each split.
#pragma once

#include "core/simulation/scenario.h"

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
