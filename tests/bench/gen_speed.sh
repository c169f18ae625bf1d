#!/usr/bin/env bash
# Synthetic data generation speed per core (gen-data is single-threaded; figures are per CPU-second,
# so a shared machine does not distort them much), against the issue's targets:
#   scenes_per_s=  nuplan-style GameFormer scenes written as .npz       target >= 500 per core
#   pairs_per_s=   waymo- and lyft-style pairs written as .npz          Table 1 scale (3.2 M) in minutes
#   table1_minutes= CPU-minutes for the paper's Table 1 counts (705,341 waymo + 2,493,369 lyft),
#                   extrapolated from the measured rates (FULL=1 generates them for real: ~4.5 GB)
#   tests/bench/gen_speed.sh [build dir, default build]     SCENES=2000 PAIRS=200000 FULL=0
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
bin=$build/uniplanner
work=$build/bench_gen
scenes=${SCENES:-2000}
pairs=${PAIRS:-200000}
waymo_pairs=705341
lyft_pairs=2493369
waymo_count=$pairs lyft_count=$pairs
if [ "${FULL:-0}" = 1 ]; then waymo_count=$waymo_pairs lyft_count=$lyft_pairs; fi

per_cpu_s() { sed -nE 's/.*= ([0-9.e+]+) per CPU-second.*/\1/p'; }
run() {  # style count -> per-CPU-second rate
  rm -rf "$work/$1"
  "$bin" gen-data --style "$1" --count "$2" --seed 1 --out "$work/$1" | per_cpu_s
}

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) (shared with other jobs)"
scene_rate=$(run nuplan "$scenes")
echo "scenes_per_s=$scene_rate  (nuplan, $scenes scenes, per CPU-second; target 500: $(awk -v r="$scene_rate" 'BEGIN { printf "%.2f", r / 500 }')x)"
waymo_rate=$(run waymo "$waymo_count")
lyft_rate=$(run lyft "$lyft_count")
echo "pairs_per_s=$(awk -v w="$waymo_rate" -v l="$lyft_rate" -v nw=$waymo_pairs -v nl=$lyft_pairs \
  'BEGIN { printf "%.0f", (nw + nl) / (nw / w + nl / l) }')  (Table 1 mix; waymo $waymo_rate, lyft $lyft_rate per CPU-second)"
echo "table1_minutes=$(awk -v w="$waymo_rate" -v l="$lyft_rate" -v nw=$waymo_pairs -v nl=$lyft_pairs \
  'BEGIN { printf "%.1f", (nw / w + nl / l) / 60 }')  (CPU-minutes for $((waymo_pairs + lyft_pairs)) pairs on one core)"
rm -rf "$work"
