#!/usr/bin/env bash
# Faults in the REAL trainer (`uniplanner train`, tiny pipeline, 2 ranks), injected on rank 1 at
# GFTM step 3 through the test-only hook UNIPLANNER_TEST_FAULT (phases/test_fault_injection.h):
#   nan_loss  -> both ranks skip step 3 alike (each logs it), the ranks' parameters stay identical
#                (checksum every step), the run finishes; with dist.non_finite=stop both ranks stop;
#   stall     -> the watchdog aborts the job with a message naming rank 1 and step 3;
#   kill      -> mpirun ends the job (no watchdog armed): rank 0 does not hang.
set -uo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
MPIRUN+=(-x UNIPLANNER_TEST_FAULT)
work=$(mktemp -d /tmp/uniplanner_train_faults.XXXXXX)
trap 'rm -rf "$work"' EXIT

# train_with_fault NAME FAULT [overrides...]: sets $status, $elapsed and $log.
train_with_fault() {
  local name=$1 fault=$2; shift 2
  log="$work/$name.log"
  local start; start=$(date +%s)
  UNIPLANNER_TEST_FAULT=$fault timeout 200 "${MPIRUN[@]}" "$UNIPLANNER_BIN" train \
    --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" "${TINY_OVERRIDES[@]}" \
    run_dir="$work/$name" data.dir="$work/data" ablation.hftdn=false main.epochs=1 "$@" > "$log" 2>&1
  status=$?
  elapsed=$(( $(date +%s) - start ))
  echo "--- $name ($fault): exit status $status after $elapsed s"
}
expect_job_ended() {
  [[ $status -ne 0 ]] || { cat "$log"; fail "$1: the job exited successfully"; }
  [[ $status -ne 124 ]] || { cat "$log"; fail "$1: the job hung until timeout(1) killed it"; }
}

train_with_fault nan nan_loss:gftm:1:3 dist.checksum_every_steps=1
[[ $status -eq 0 ]] || { cat "$log"; fail "a NaN loss on one rank ended the run"; }
for rank in 0 1; do
  grep -q "\[rank $rank\] .*\[gftm\] step 3: non-finite loss on rank(s) 1; step skipped on every rank" "$log" ||
    { cat "$log"; fail "rank $rank did not skip step 3"; }
done
[[ $(grep -c "step skipped on every rank" "$log") -eq 2 ]] || { cat "$log"; fail "more than step 3 was skipped"; }
grep -q '"event":"evaluation".*"skipped_steps":1' "$work/nan/metrics/gftm.jsonl" ||
  fail "the gftm metrics do not record one skipped step: $(cat "$work/nan/metrics/gftm.jsonl")"
grep -q "| gftm | trained |" "$log" || { cat "$log"; fail "no results table after the skipped step"; }

train_with_fault nan_stop nan_loss:gftm:1:3 dist.non_finite=stop
expect_job_ended "non_finite=stop"
[[ $(grep -c "step 3: non-finite loss on rank(s) 1; stopping (policy: stop)" "$log") -eq 2 ]] ||
  { cat "$log"; fail "not both ranks stopped with a clear message"; }

train_with_fault stall stall:gftm:1:3 dist.step_timeout_seconds=3
expect_job_ended "stall"
(( elapsed < 100 )) || fail "the stalled job ended only after ${elapsed} s"
grep -q "uniplanner watchdog: rank 1 step 3 exceeded 3 s (phase: compute)" "$log" ||
  { cat "$log"; fail "no watchdog message naming rank 1 and step 3"; }

train_with_fault kill kill:gftm:1:3 dist.step_timeout_seconds=0
expect_job_ended "kill"
grep -qi "signal 9" "$log" || { cat "$log"; fail "mpirun did not report the killed rank"; }
echo "PASS: NaN skipped alike on both ranks, stop policy, watchdog, killed rank (train command)"
