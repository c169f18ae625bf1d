// Shared gtest expectation for the dictionary tests: two dictionaries agree in every field.
#pragma once

#include "core/dictionary/trajectory_dictionary.h"

namespace up {

void expect_same_dictionary(const TrajectoryDictionary& a, const TrajectoryDictionary& b);

}  // namespace up
