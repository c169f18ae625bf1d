#!/usr/bin/env bash
# The step watchdog ends a job whose rank 1 stalls (sleeps 120 s) in step 3: MPI_Abort within the
# 2 s timeout plus launch time, long before the stall would end, with a message naming the
# stalled rank and the step. Scenario: tests/mpi/dist/fault_scenarios_test.cpp.
set -uo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/fault_scenario.sh"
run_fault_scenario stall StalledRankIsAbortedByTheWatchdog UNIPLANNER_STEP_TIMEOUT=2
expect_job_ended
(( elapsed < 60 )) || fail "the job ended only after ${elapsed} s; the stall lasts 120 s"
grep -q "uniplanner watchdog: rank 1 step 3 exceeded 2 s (phase: compute)" "$log" ||
  fail "no watchdog message naming rank 1 and step 3"
grep -q "rank 1 finished step 3" "$log" && fail "rank 1 went on past the stalled step"
echo "PASS: the watchdog aborted the stalled job"
