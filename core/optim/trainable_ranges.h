// The trainable part of a parameter store as contiguous element ranges: what the optimiser and
// gradient clipping walk, so frozen modules cost nothing and adjacent parameters are one loop.
#pragma once

#include "core/tensor/parameter_store.h"

#include <vector>

namespace up {

struct ElementRange {
  int64_t begin = 0;  // first element in the value / gradient block
  int64_t end = 0;    // one past the last
};

// Ranges in block order; adjacent trainable parameters are merged into one range.
std::vector<ElementRange> trainable_ranges(const ParameterStore& store);

}  // namespace up
