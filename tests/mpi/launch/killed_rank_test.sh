#!/usr/bin/env bash
# A rank that dies (SIGKILL in step 3, no watchdog armed) makes mpirun end the whole job: rank 0,
# waiting in the gradient all-reduce, must not hang. Scenario: tests/mpi/dist/fault_scenarios_test.cpp.
set -uo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/fault_scenario.sh"
run_fault_scenario kill KilledRankEndsTheJob
expect_job_ended
grep -q "rank 0 finished step 3" "$log" && fail "rank 0 completed a step without rank 1"
grep -qi "signal 9" "$log" || fail "mpirun did not report the killed rank"
echo "PASS: the job ended after a rank was killed"
