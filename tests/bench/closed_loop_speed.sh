#!/usr/bin/env bash
# Closed-loop simulation speed: scenario-seconds simulated per wall-second per core, for the log
# replay baseline, the IDM planner, PDM-Closed and the learned UniPlanner planner at paper size, raw
# (uniplanner_raw) and with GameFormer-Planner's planning stack (uniplanner)
# (launch/configs/paper.yaml network; random weights: every phase trained for 0 epochs on a few
# synthetic scenes, which is what the speed depends on), without and with HFTDN (the retrieval
# runs on the small dictionary of those scenes). All run side by side in this one script (the
# machine may be shared: compare the ratios, not the absolute figures), one process, one thread.
# The paper-size network is slow, so its rows (and a log-replay row for their ratio) run on
# LEARNED_TYPES only.
#   tests/bench/closed_loop_speed.sh [build/uniplanner] [per-type]
set -euo pipefail
BIN=${1:-build/uniplanner}
PER_TYPE=${2:-1}
LEARNED_TYPES=${LEARNED_TYPES:-following_lane_with_lead,starting_left_turn}
SOURCE_DIR=$(cd "$(dirname "$0")/../.." && pwd)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
export OMP_NUM_THREADS=1

"$BIN" train --config "$SOURCE_DIR/launch/configs/paper.yaml" run_dir="$OUT/paper" data.dir="$OUT/data" \
  data.generate_when_absent=true data.train_scenes=4 data.heldout_scenes=2 data.pairs=256 data.heldout_pairs=16 \
  gftm.epochs=0 main.epochs=0 hftdn.epochs=0 main.lr_milestones=[] gftm.batch_size=16 main.batch_size=2 \
  hftdn.batch_size=2 > "$OUT/train.log" 2>&1 || { cat "$OUT/train.log"; exit 1; }

speed() {  # agents planner [checkpoint [types]] -> scenario-s per wall-s per core
  local agents=$1 planner=$2 checkpoint=${3:-} types=${4:-}
  "$BIN" simulate --planner "$planner" ${checkpoint:+--checkpoint "$checkpoint"} ${types:+--types "$types"} \
    --agents "$agents" --per-type "$PER_TYPE" --output "$OUT/sim" |
    sed -n 's/.*: \([0-9.e+]*\) scenario-s per wall-s per core/\1/p'
}
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc --all) cores; $PER_TYPE scenario(s) per type"
printf "%-26s %-13s %14s %10s\n" planner agents "scn-s/wall-s" "vs log"  # vs the log_replay row above
row() {  # name agents speed base
  printf "%-26s %-13s %14.2f %10.3f\n" "$1" "$2" "$3" "$(echo "$3 / $4" | bc -l)"
}
for agents in non-reactive reactive; do
  base=$(speed "$agents" log_replay)
  row log_replay "$agents" "$base" "$base"
  row idm "$agents" "$(speed "$agents" idm)" "$base"
  row pdm_closed "$agents" "$(speed "$agents" pdm_closed)" "$base"
  base=$(speed "$agents" log_replay "" "$LEARNED_TYPES")
  row "log_replay (LEARNED_TYPES)" "$agents" "$base" "$base"
  for planner in uniplanner_raw uniplanner; do  # the bare network, then with the planning stack
    row "$planner paper (main)" "$agents" "$(speed "$agents" $planner "$OUT/paper/checkpoints/main-final.ckpt" "$LEARNED_TYPES")" "$base"
    row "$planner paper (HFTDN)" "$agents" "$(speed "$agents" $planner "$OUT/paper/final.ckpt" "$LEARNED_TYPES")" "$base"
  done
done
