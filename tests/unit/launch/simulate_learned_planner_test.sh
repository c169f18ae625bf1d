#!/usr/bin/env bash
# `simulate --planner uniplanner` (the network with the planning stack) and `uniplanner_raw` on
# checkpoints of a tiny trained run (one process): the final (HFTDN) checkpoint and the main-phase
# checkpoint simulate a split to finite scores, the same on a second run; the stacked planner
# reports its planning steps and fallbacks, the raw one none; a missing, corrupt or GFTM checkpoint
# and a missing dictionary are clear errors.
set -euo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
work=$(mktemp -d /tmp/uniplanner_simulate_learned.XXXXXX)
trap 'rm -rf "$work"' EXIT

"$UNIPLANNER_BIN" train --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" "${TINY_OVERRIDES[@]}" \
  run_dir="$work/run" data.dir="$work/data" > "$work/train.log" 2>&1 || { cat "$work/train.log"; fail "training failed"; }

# simulate NAME CHECKPOINT [more args]: the learned planner ($PLANNER, default uniplanner) on 3
# scenarios of synth-random.
simulate() {
  local name=$1 checkpoint=$2
  shift 2
  "$UNIPLANNER_BIN" simulate --planner "${PLANNER:-uniplanner}" --checkpoint "$checkpoint" --split synth-random --per-type 1 \
    --types stopping_with_lead,starting_left_turn,near_multiple_vehicles --output "$work/$name" "$@"
}

for run in first second; do
  simulate "$run" "$work/run/final.ckpt" > "$work/$run.log" 2>&1 || { cat "$work/$run.log"; fail "$run simulation failed"; }
done
csv="$work/first/uniplanner_synth-random_non-reactive_scenarios.csv"
[ "$(tail -n +2 "$csv" | wc -l)" -eq 3 ] || { cat "$csv"; fail "expected 3 scenarios"; }
grep -Eqi ',-?(nan|inf),' "$csv" && { cat "$csv"; fail "a non-finite metric"; }
grep -q "^| \*\*overall\*\* |" "$work/first.log" || { cat "$work/first.log"; fail "no overall row"; }
cmp -s "$csv" "$work/second/uniplanner_synth-random_non-reactive_scenarios.csv" || fail "the same seed gave different scores"
# planning_steps (column 12) is 150 for every scenario; the per-type fallback share is printed.
awk -F, 'NR > 1 && $12 != 150 { exit 1 }' "$csv" || { cat "$csv"; fail "the stack did not report 150 planning steps"; }
grep -q "planning steps that fell back to the raw network plan" "$work/first.log" ||
  { cat "$work/first.log"; fail "no fallback table"; }

PLANNER=uniplanner_raw simulate raw "$work/run/final.ckpt" > "$work/raw.log" 2>&1 ||
  { cat "$work/raw.log"; fail "uniplanner_raw failed"; }
raw_csv="$work/raw/uniplanner_raw_synth-random_non-reactive_scenarios.csv"
awk -F, 'NR > 1 && ($12 != 0 || $13 != 0) { exit 1 }' "$raw_csv" || { cat "$raw_csv"; fail "the raw planner reported steps"; }
grep -q "fell back" "$work/raw.log" && { cat "$work/raw.log"; fail "a fallback table for the raw planner"; }

simulate main "$work/run/checkpoints/main-final.ckpt" --agents reactive > "$work/main.log" 2>&1 ||
  { cat "$work/main.log"; fail "the main-phase checkpoint did not simulate"; }
grep -q "^| \*\*overall\*\* |" "$work/main.log" || { cat "$work/main.log"; fail "no overall row for the main checkpoint"; }

# expect_error WHAT ARGS...: the command fails and stderr contains WHAT.
expect_error() {
  local what=$1
  shift
  if "$@" > "$work/bad.out" 2> "$work/bad.err"; then fail "accepted: $*"; fi
  grep -qF "$what" "$work/bad.err" || fail "unclear error for $*: $(cat "$work/bad.err")"
}
expect_error "$work/none.ckpt: no such checkpoint file" simulate bad "$work/none.ckpt"
head -c 1000 "$work/run/final.ckpt" > "$work/truncated.ckpt"
expect_error "$work/truncated.ckpt:" simulate bad "$work/truncated.ckpt"
expect_error "holds no planner" simulate bad "$work/run/checkpoints/gftm-final.ckpt"
mkdir "$work/moved"
cp "$work/run/final.ckpt" "$work/moved/final.ckpt"
expect_error "dictionary $work/moved/dictionary.bin does not exist" simulate bad "$work/moved/final.ckpt"
simulate moved "$work/moved/final.ckpt" --dictionary "$work/run/dictionary.bin" > "$work/moved.log" 2>&1 ||
  { cat "$work/moved.log"; fail "--dictionary was not used"; }
expect_error "needs --checkpoint" "$UNIPLANNER_BIN" simulate --planner uniplanner
echo "simulate learned planner: OK"
