#!/usr/bin/env bash
# Loader throughput next to training throughput, measured side by side in one run (the machine is
# shared and noisy: compare the ratio, not the absolute figures).
#   scenes: `uniplanner loader-bench` on packed synthetic nuplan scenes vs `uniplanner bench main`
#   pairs:  `uniplanner loader-bench` on packed waymo pairs       vs `uniplanner bench gftm`
# A training benchmark that is not in this build (its branch not merged yet) is reported as
# missing. Target: loader >= 20x the training rate.
#   tests/bench/loader_vs_training.sh [build dir, default build]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
bin=$build/uniplanner
work=$build/bench_loader
rm -rf "$work"
"$bin" pack --generate nuplan --count 300 --seed 1 --out "$work/scenes" > /dev/null
"$bin" pack --generate waymo --count 50000 --seed 1 --out "$work/pairs" > /dev/null

value() { grep -E "^$1=" | tail -1 | cut -d= -f2; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a / b }'; }
has_bench() { "$bin" bench --help 2>/dev/null | grep -qE "^ +$1( |$)"; }

report() {  # name loader_output training_output
  local lw lc tw tc
  lw=$(echo "$2" | value samples_per_s); lc=$(echo "$2" | value cpu_samples_per_s)
  tw=$(echo "$3" | value samples_per_s); tc=$(echo "$3" | value cpu_samples_per_s || true)
  echo "$1: loader ${lw} samples/s wall (${lc} per CPU-s) | training ${tw} samples/s wall${tc:+ (${tc} per CPU-s)}" \
       "| loader/training = $(ratio "$lw" "$tw")x wall"
}

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) (shared with other jobs)"
scene_loader=$("$bin" loader-bench "$work/scenes" --batch 32 --epochs 3)
if has_bench main; then
  report "scenes (batch 32)" "$scene_loader" "$("$bin" bench main --batch 32 --steps 3)"
else
  echo "scenes: loader $(echo "$scene_loader" | value samples_per_s) samples/s; bench main not in this build"
fi
pair_loader=$("$bin" loader-bench "$work/pairs" --batch 1000 --epochs 3)
if has_bench gftm; then
  report "pairs (batch 1000)" "$pair_loader" "$("$bin" bench gftm --batch 1000 --steps 3)"
else
  echo "pairs: loader $(echo "$pair_loader" | value samples_per_s) samples/s; bench gftm not in this build"
fi
