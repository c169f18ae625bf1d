# Sourced by the fault tests: run_fault_scenario <scenario> <gtest name> [env=value ...] runs
# tests/mpi/dist/fault_scenarios_test.cpp's scenario under mpirun -np 2 (at most 100 s), prints its
# output and sets $log (the output file), $status (mpirun's exit status) and $elapsed (seconds).
# expect_job_ended checks the part every scenario shares: the job failed, and did not hang.
exe="$UNIPLANNER_BUILD_DIR/tests/mpi_fault_scenarios_test"
log=$(mktemp)
trap 'rm -f "$log"' EXIT

fail() { echo "FAIL: $*"; exit 1; }

run_fault_scenario() {
  local scenario=$1 test_name=$2; shift 2
  local start; start=$(date +%s)
  env UNIPLANNER_FAULT_SCENARIO="$scenario" "$@" timeout 100 \
    mpirun -np 2 --oversubscribe --allow-run-as-root --bind-to none \
    -x UNIPLANNER_FAULT_SCENARIO -x UNIPLANNER_STEP_TIMEOUT \
    "$exe" --gtest_filter="FaultScenario.$test_name" >"$log" 2>&1
  status=$?
  elapsed=$(( $(date +%s) - start ))
  cat "$log"
  echo "exit status $status after ${elapsed} s"
}

expect_job_ended() {
  [[ $status -ne 0 ]] || fail "the job exited successfully"
  [[ $status -ne 124 ]] || fail "the job hung until timeout(1) killed it"
  grep -q "rank 0 finished step 2" "$log" || fail "the scenario did not train before the fault"
}
