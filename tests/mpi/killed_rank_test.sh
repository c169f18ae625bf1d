#!/usr/bin/env bash
# A rank that dies (SIGKILL in step 3, no watchdog armed) makes mpirun end the whole job: rank 0,
# waiting in the gradient all-reduce, must not hang. Scenario: tests/mpi/fault_scenarios_test.cpp.
set -uo pipefail
exe="$UNIPLANNER_BUILD_DIR/tests/mpi_fault_scenarios_test"
log=$(mktemp); trap 'rm -f "$log"' EXIT
start=$(date +%s)
UNIPLANNER_FAULT_SCENARIO=kill timeout 100 \
  mpirun -np 2 --oversubscribe --allow-run-as-root --bind-to none -x UNIPLANNER_FAULT_SCENARIO \
  "$exe" --gtest_filter=FaultScenario.KilledRankEndsTheJob >"$log" 2>&1
status=$?
elapsed=$(( $(date +%s) - start ))
cat "$log"
echo "exit status $status after ${elapsed} s"
fail() { echo "FAIL: $*"; exit 1; }
[[ $status -ne 0 ]] || fail "the job exited successfully"
[[ $status -ne 124 ]] || fail "the job hung until timeout(1) killed it"
grep -q "rank 0 finished step 2" "$log" || fail "the scenario did not train before the kill"
grep -q "rank 0 finished step 3" "$log" && fail "rank 0 completed a step without rank 1"
grep -qi "signal 9" "$log" || fail "mpirun did not report the killed rank"
echo "PASS: the job ended after a rank was killed"
