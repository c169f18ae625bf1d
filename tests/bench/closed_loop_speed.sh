#!/usr/bin/env bash
# Closed-loop simulation speed: scenario-seconds simulated per wall-second per core, for the log
# replay baseline, the IDM planner and PDM-Closed, run side by side in this one script (the
# machine may be shared: compare the ratios, not the absolute figures). Reactive agents cost
# more than log replay; both are measured.
#   tests/bench/closed_loop_speed.sh [build/uniplanner] [per-type]
set -euo pipefail
BIN=${1:-build/uniplanner}
PER_TYPE=${2:-2}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
speed() {  # planner agents -> scenario-s per wall-s per core
  "$BIN" simulate --planner "$1" --agents "$2" --per-type "$PER_TYPE" --output "$OUT" |
    sed -n 's/.*: \([0-9.e+]*\) scenario-s per wall-s per core/\1/p'
}
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
printf "%-12s %-13s %14s %10s\n" planner agents "scn-s/wall-s" "vs log"
for agents in non-reactive reactive; do
  base=$(speed log_replay "$agents")
  for planner in log_replay idm pdm_closed; do
    s=$([ "$planner" = log_replay ] && echo "$base" || speed "$planner" "$agents")
    printf "%-12s %-13s %14.2f %10.3f\n" "$planner" "$agents" "$s" "$(echo "$s / $base" | bc -l)"
  done
done
