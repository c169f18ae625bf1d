// The one Communicator of an mpi test executable. MPI can be initialised once per process, so
// every TEST shares it; it is finalised at exit, after gtest's main has returned.
#pragma once

#include "dist/communicator.h"

namespace up::testing {

inline dist::Communicator& test_world() {
  static dist::Communicator world;
  return world;
}

}  // namespace up::testing
