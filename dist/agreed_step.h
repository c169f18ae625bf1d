// Steps whose outcome every rank agrees on, so no rank is left waiting in a collective that a
// failed rank never reaches.
//
//   run_agreed(comm, "reading pair files", [&] { ... });       // every rank runs the step
//   run_on_root_agreed(comm, "writing config.txt", [&] { ... }); // rank 0 runs it, the others wait
//
// If the step threw on any rank, every rank throws: a rank that failed its own message, the others
// "WHAT failed on rank R" (the lowest rank that failed). Collective: every rank calls it, in
// the same order. It is also a barrier: no rank returns before every rank finished the step, so
// files rank 0 wrote are there for the others to read.
#pragma once

#include "dist/communicator.h"

#include <cstdint>
#include <exception>
#include <stdexcept>
#include <string>

namespace up::dist {

template <typename Step>
void run_agreed(const Communicator& comm, const char* what, Step step) {
  std::string error;
  try {
    step();
  } catch (const std::exception& e) {
    error = e.what();
  }
  const int32_t failed_rank = comm.allreduce<int32_t>(error.empty() ? comm.size() : comm.rank(), ReduceOp::kMin);
  if (failed_rank == comm.size()) return;
  if (!error.empty()) throw std::runtime_error(error);
  throw std::runtime_error(std::string(what) + " failed on rank " + std::to_string(failed_rank));
}

template <typename Step>
void run_on_root_agreed(const Communicator& comm, const char* what, Step step) {
  run_agreed(comm, what, [&] {
    if (comm.is_root()) step();
  });
}

}  // namespace up::dist
