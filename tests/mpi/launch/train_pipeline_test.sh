#!/usr/bin/env bash
# The pipeline end to end under mpirun -np 2 at tiny sizes: synthetic data generated when absent,
# the four stages, the results table, RUN_DIR/final.ckpt; a second run skips every stage and
# keeps the parameters; configuration errors end with a clear message and exit 1.
set -euo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
work=$(mktemp -d /tmp/uniplanner_train_pipeline.XXXXXX)
trap 'rm -rf "$work"' EXIT

tiny_train "$work/run" "$work/data" > "$work/first.log" 2>&1 || { cat "$work/first.log"; fail "first run failed"; }
grep -q "| phase | outcome | final loss | held-out loss | ADE (m) | FDE (m) | AHE (rad) | FHE (rad) |" "$work/first.log" || fail "no results table"
for phase in gftm main dictionary hftdn; do
  grep -Eq "^\| $phase \| (trained|built) \|" "$work/first.log" || { cat "$work/first.log"; fail "$phase did not run"; }
done
[ -f "$work/data/SYNTHETIC" ] || fail "no synthetic data generated"
[ -f "$work/run/final.ckpt" ] || fail "no final.ckpt"
[ -s "$work/run/metrics/main.jsonl" ] || fail "no metrics file for main"
first=$(params_of "$work/run/final.ckpt")
"$UNIPLANNER_BIN" checkpoint inspect "$work/run/final.ckpt" | grep -q "^world_size=2$" || fail "world size not recorded"

# eval of the final checkpoint on 2 ranks reproduces the results table's hftdn figures.
"${MPIRUN[@]}" "$UNIPLANNER_BIN" eval --checkpoint "$work/run/final.ckpt" --csv "$work/eval.csv" > "$work/eval.log" 2>&1 ||
  { cat "$work/eval.log"; fail "eval failed"; }
grep -q "| checkpoint phase | scenes | loss | ADE (m) | FDE (m) | AHE (rad) | FHE (rad) | minADE (m) | minFDE (m) |" "$work/eval.log" ||
  { cat "$work/eval.log"; fail "no eval table"; }
[ "$(head -n 1 "$work/eval.csv")" = "phase,examples,loss,ade,fde,ahe,fhe,min_ade,min_fde" ] || fail "bad eval CSV header"
table_row=$(grep -E "^\| hftdn \| trained \|" "$work/first.log" | cut -d'|' -f5-9)
eval_row=$(grep -E "^\| hftdn \| 4 \|" "$work/eval.log" | cut -d'|' -f4-8)
[ -n "$eval_row" ] && [ "$eval_row" = "$table_row" ] || { cat "$work/eval.log"; fail "eval ($eval_row) differs from the table ($table_row)"; }

tiny_train "$work/run" "$work/data" > "$work/second.log" 2>&1 || { cat "$work/second.log"; fail "second run failed"; }
[ "$(grep -c 'skipped (done)' "$work/second.log")" -ge 4 ] || { cat "$work/second.log"; fail "second run did not skip"; }
[ "$(params_of "$work/run/final.ckpt")" = "$first" ] || fail "skipping changed the parameters"

if "$UNIPLANNER_BIN" train --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" main.lr=fast 2> "$work/bad.err"; then
  fail "a bad value was accepted"
fi
grep -q "key 'main.lr': expected a finite number, got 'fast'" "$work/bad.err" || fail "unclear error: $(cat "$work/bad.err")"
if "$UNIPLANNER_BIN" train --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" gftm.epoch=3 2> "$work/bad.err"; then
  fail "an unknown key was accepted"
fi
grep -q "unknown key 'gftm.epoch' (did you mean 'gftm.epochs'?)" "$work/bad.err" || fail "unclear error: $(cat "$work/bad.err")"
echo "train pipeline: OK ($first)"
