#!/usr/bin/env bash
# The step watchdog ends a job whose rank 1 stalls (sleeps 120 s) in step 3: MPI_Abort within the
# 2 s timeout plus launch time, long before the stall would end, with a message naming the
# stalled rank and the step. Scenario: tests/mpi/fault_scenarios_test.cpp.
set -uo pipefail
exe="$UNIPLANNER_BUILD_DIR/tests/mpi_fault_scenarios_test"
log=$(mktemp); trap 'rm -f "$log"' EXIT
start=$(date +%s)
UNIPLANNER_FAULT_SCENARIO=stall UNIPLANNER_STEP_TIMEOUT=2 timeout 100 \
  mpirun -np 2 --oversubscribe --allow-run-as-root --bind-to none \
  -x UNIPLANNER_FAULT_SCENARIO -x UNIPLANNER_STEP_TIMEOUT \
  "$exe" --gtest_filter=FaultScenario.StalledRankIsAbortedByTheWatchdog >"$log" 2>&1
status=$?
elapsed=$(( $(date +%s) - start ))
cat "$log"
echo "exit status $status after ${elapsed} s"
fail() { echo "FAIL: $*"; exit 1; }
[[ $status -ne 0 ]] || fail "the job exited successfully"
[[ $status -ne 124 ]] || fail "the job hung until timeout(1) killed it"
(( elapsed < 60 )) || fail "the job ended only after ${elapsed} s; the stall lasts 120 s"
grep -q "uniplanner watchdog: rank 1 step 3 exceeded 2 s (phase: compute)" "$log" ||
  fail "no watchdog message naming rank 1 and step 3"
grep -q "rank 1 finished step 3" "$log" && fail "rank 1 went on past the stalled step"
grep -q "rank 0 finished step 2" "$log" || fail "the scenario did not train before the stall"
echo "PASS: watchdog aborted the stalled job"
