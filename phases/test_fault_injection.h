// TEST-ONLY fault injection for the mpi tests of the real trainer (tests/mpi/launch/train_faults_test.sh,
// rank_failure_test.sh).
//
//   UNIPLANNER_TEST_FAULT=KIND:PHASE:RANK:STEP     e.g.  nan_loss:gftm:1:3
//
// makes rank RANK, in phase PHASE ("gftm", "main", "hftdn") at optimiser step STEP, right after
// its forward/backward:
//   nan_loss  report a NaN loss for the step (what a diverging batch does);
//   stall     sleep for an hour inside the step (what a stuck rank does);
//   kill      SIGKILL itself (what a crashed node does);
//   error     throw std::runtime_error on this rank only (what a failed read or a bad record does).
// Unset (the normal case) it does nothing. A malformed value is an error naming the variable.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace up::phases {

class TestFaultInjection {
 public:
  static TestFaultInjection from_environment();  // reads UNIPLANNER_TEST_FAULT

  // The loss the step reports: `loss`, or NaN for nan_loss; never returns for stall, kill and error.
  double apply(std::string_view phase, int rank, int64_t step, double loss) const;

 private:
  enum class Kind { kNone, kNanLoss, kStall, kKill, kError };
  Kind kind_ = Kind::kNone;
  std::string phase_;
  int rank_ = -1;
  int64_t step_ = -1;
};

}  // namespace up::phases
