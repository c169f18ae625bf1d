#!/usr/bin/env bash
# The closed-loop table of a trained run: log replay, IDM, PDM-Closed, the bare network
# (uniplanner_raw) and the network with GameFormer-Planner's stack (uniplanner), NR-CLS and R-CLS
# on synth-random and synth-hard, one `simulate` per (planner, split, agents) under mpirun.
#   launch/scripts/closed_loop_table.sh RUN_DIR     scores RUN_DIR/final.ckpt into RUN_DIR/closed_loop/
#   launch/scripts/closed_loop_table.sh             only the rule-based planners (fills the cache)
# Env: RANKS (2), PER_TYPE (4), HARD_CANDIDATES (12), SPLIT_SEED (2026), BASELINE_CACHE
# (runs/closed_loop_baselines). The rule-based planners do not depend on the run: their results
# are cached in BASELINE_CACHE under a key of the split options and the git trees of the code they
# run (core/simulation, core/world, core/data), and re-used by later runs; synth-hard's PDM-Closed
# selection is made once there too. Delete the cache after changing that code outside git.
# Prints the table and writes RUN_DIR/closed_loop/closed_loop_table.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
run_dir=${1:-}
ranks=${RANKS:-2} per_type=${PER_TYPE:-4} hard=${HARD_CANDIDATES:-12} seed=${SPLIT_SEED:-2026}
code=$(for tree in core/simulation core/world core/data; do git rev-parse "HEAD:$tree" 2>/dev/null | cut -c1-7; done | paste -sd-)
cache=${BASELINE_CACHE:-runs/closed_loop_baselines}/seed${seed}_${per_type}of${hard}_${code:-nogit}
mkdir -p "$cache"
split_args=(--per-type "$per_type" --hard-candidates "$hard" --seed "$seed")

simulate() {  # planner split agents output-dir [extra simulate arguments]
  local planner=$1 split=$2 agents=$3 dir=$4
  shift 4
  echo "[closed loop $(date +%H:%M:%S)] $planner on $split, $agents agents"
  mpirun -np "$ranks" --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 build/uniplanner simulate \
    --planner "$planner" --split "$split" --agents "$agents" "${split_args[@]}" --output "$dir" "$@" \
    >"$dir/${planner}_${split}_${agents}.log" 2>&1 || { cat "$dir/${planner}_${split}_${agents}.log"; exit 1; }
}

splits=(synth-random synth-hard) modes=(non-reactive reactive)
for split in "${splits[@]}"; do
  for agents in "${modes[@]}"; do
    for planner in log_replay idm pdm_closed; do
      [ -f "$cache/${planner}_${split}_${agents}.csv" ] || simulate "$planner" "$split" "$agents" "$cache"
    done
  done
done
[ -n "$run_dir" ] || exit 0
out=$run_dir/closed_loop
mkdir -p "$out"
cp -f "$cache"/synth-hard_seed*.txt "$out/"  # synth-hard, chosen once by the cached PDM-Closed runs
for split in "${splits[@]}"; do
  for agents in "${modes[@]}"; do
    for planner in uniplanner_raw uniplanner; do
      simulate "$planner" "$split" "$agents" "$out" --checkpoint "$run_dir/final.ckpt"
    done
  done
done

overall() {  # the overall score of DIR/PLANNER_SPLIT_AGENTS.csv
  awk -F, '$1 == "overall" { printf "%.2f", $3 }' "$1/$2_$3_$4.csv"
}
{
  echo "| planner | synth-random NR-CLS | synth-random R-CLS | synth-hard NR-CLS | synth-hard R-CLS |"
  echo "|---|---:|---:|---:|---:|"
  for row in "log replay:log_replay:$cache" "IDM:idm:$cache" "PDM-Closed:pdm_closed:$cache" \
             "UniPlanner raw:uniplanner_raw:$out" "UniPlanner with the stack:uniplanner:$out"; do
    IFS=: read -r label planner dir <<<"$row"
    line="| $label"
    for split in "${splits[@]}"; do
      for agents in "${modes[@]}"; do line+=" | $(overall "$dir" "$planner" "$split" "$agents")"; done
    done
    echo "$line |"
  done
  echo
  echo "$((13 * per_type)) scenarios per split (seed $seed; synth-hard: the $per_type lowest of $hard PDM-Closed runs per type)."
  echo "Per scenario: $out/<planner>_<split>_<agents>_scenarios.csv; rule-based planners: $cache/."
  for split in "${splits[@]}"; do
    for agents in "${modes[@]}"; do  # the stack's fallbacks, as simulate printed them
      echo
      echo "UniPlanner with the stack, $split, $agents agents: planning steps that fell back to the raw plan"
      awk '/planning steps that fell back/ { on = 1; next } /^wrote / { on = 0 } on' "$out/uniplanner_${split}_${agents}.log"
    done
  done
} | tee "$out/closed_loop_table.md"
