#!/usr/bin/env bash
# `ablate` at tiny size: four training runs give the eight rows of Tables 4-5, the GFTM
# pre-training and the dictionary are made once and reused (skipped) by the later runs, every
# row has NR-CLS / R-CLS in [0, 100] on both splits, and a second ablate skips all training and
# gives the same table.
set -euo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
work=$(mktemp -d /tmp/uniplanner_ablate.XXXXXX)
trap 'rm -rf "$work"' EXIT

ablate() {
  "$UNIPLANNER_BIN" ablate --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" "${TINY_OVERRIDES[@]}" \
    run_dir="$work/run" data.dir="$work/data" --per-type 1 --hard-candidates 2 --types stopping_with_lead,starting_left_turn
}
ablate > "$work/first.log" 2>&1 || { cat "$work/first.log"; fail "ablate failed"; }
for run in baseline gftm s2d gftm_s2d; do
  [ -f "$work/run/$run/final.ckpt" ] || { cat "$work/first.log"; fail "no final checkpoint for $run"; }
done
# One GFTM pre-training shared by gftm_s2d and gftm (s2d has its untrained one); one dictionary.
[ "$(grep -c '\[gftm\] phase starts' "$work/first.log")" -eq 3 ] || fail "expected 3 GFTM stage starts"
[ "$(grep -c '\[gftm\] already done with this configuration: skipped' "$work/first.log")" -eq 1 ] || fail "GFTM not shared"
[ "$(grep -c '\[dictionary\] already built with this configuration: skipped' "$work/first.log")" -eq 3 ] ||
  fail "dictionary not shared"

csv="$work/run/ablation/ablation.csv"
[ "$(tail -n +2 "$csv" | wc -l)" -eq 16 ] || { cat "$csv"; fail "expected 8 rows x 2 splits"; }
head -1 "$csv" | grep -qx "split,hftdn,gftm,s2d,nr_cls,r_cls,raw_nr_cls,raw_r_cls,checkpoint" ||
  { cat "$csv"; fail "not the stacked and raw columns"; }
awk -F, 'NR > 1 { for (i = 5; i <= 8; ++i) if (!($i >= 0 && $i <= 100)) exit 1 }' "$csv" ||
  { cat "$csv"; fail "a score outside [0, 100]"; }
grep -q "^synth-random,0,0,0,.*/baseline/checkpoints/main-final.ckpt$" "$csv" || fail "baseline row not the main checkpoint"
grep -q "^synth-hard,1,1,1,.*/gftm_s2d/final.ckpt$" "$csv" || fail "full row not the final checkpoint"
grep -q "| HFTDN | GFTM | S2D | NR-CLS | R-CLS | raw NR-CLS | raw R-CLS |" "$work/first.log" || fail "no table printed"
[ "$(grep -c '| ✓ | ✓ | ✓ |' "$work/run/ablation/ablation.md")" -eq 2 ] || fail "no full row in both tables"

cp "$csv" "$work/first.csv"
ablate > "$work/second.log" 2>&1 || { cat "$work/second.log"; fail "second ablate failed"; }
grep -q "done: train loss" "$work/second.log" && { cat "$work/second.log"; fail "the second ablate trained again"; }
cmp -s "$work/first.csv" "$csv" || { diff "$work/first.csv" "$csv"; fail "the same runs and seed gave different scores"; }
echo "ablate: OK"
