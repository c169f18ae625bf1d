// Cross-rank consistency of the parameters: broadcast from rank 0 (start and every resume, never
// averaged) and a bit-exact checksum that proves every rank still holds the same values.
//
// Data-parallel ranks apply the same update to the same reduced gradient, so their parameters
// must stay bit-identical; any difference means a bug (a rank-dependent code path, a missed
// broadcast after resume, memory corruption), and training on would silently average nonsense.
#pragma once

#include "core/tensor/parameter_store.h"
#include "dist/communicator.h"

#include <cstdint>
#include <span>
#include <stdexcept>

namespace up::dist {

// Thrown on EVERY rank (they all see the same gathered checksums), so no rank is left waiting.
class RanksDivergedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A 64-bit hash of the exact bits of `values` (order-sensitive).
uint64_t checksum_of(std::span<const float> values);

// Copies rank 0's whole parameter block (frozen parameters included) to every rank.
void broadcast_parameters(const Communicator& comm, ParameterStore& store);

// Compares the parameter checksums of all ranks; on a mismatch throws RanksDivergedError naming
// the step, the ranks that differ from rank 0 and the first parameter (by state_dict name) whose
// values differ.
void check_parameters_agree(const Communicator& comm, const ParameterStore& store, int64_t step);

}  // namespace up::dist
