#!/usr/bin/env bash
# Retrieval benchmark (not a ctest): `query-dict` throughput on one thread, 4,096 held-out world
# queries per batch, 20 batches a run, on two dictionaries:
#   world  the 3.2 M-pair world dictionary of tests/bench/dict_bench.sh ($DICT_BENCH_DIR/two.updict,
#          24,892 entries), queries $DICT_BENCH_DIR/queries/pairs_waymo_00000.npz (made if missing);
#   paper  a paper-sized one, `build-dict --synthetic-pairs 400000` (3,999 entries; the paper's
#          has 3,909), built once into $RETRIEVAL_BENCH_DIR.
# Prints, per dictionary, retrieval_queries_per_cpu_s (best and median of RETRIEVAL_BENCH_ROUNDS
# runs, default 5: CPU time, which a shared machine distorts less than wall time) with the load
# average. With BASELINE_BIN (another build's uniplanner, e.g. main's) the two binaries run
# interleaved, the ratio of the medians is printed, and results_identical= says whether both
# return the same entries and scores for every query (at the precision both print).
#   DICT_BENCH_DIR=/tmp/db BASELINE_BIN=/work/main/build/uniplanner tests/bench/retrieval_bench.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${UNIPLANNER_BIN:-build/uniplanner}
baseline=${BASELINE_BIN:-}
rounds=${RETRIEVAL_BENCH_ROUNDS:-5}
data=${DICT_BENCH_DIR:?set DICT_BENCH_DIR to the directory of tests/bench/dict_bench.sh}
work=${RETRIEVAL_BENCH_DIR:-$(mktemp -d)}
mkdir -p "$work"
load() { echo "load average $(cut -d' ' -f1-3 /proc/loadavg) on $(getconf _NPROCESSORS_ONLN) cores"; }

world=$data/two.updict
[ -f "$world" ] || world=$data/one.updict
[ -f "$world" ] || { echo "no $data/two.updict: run tests/bench/dict_bench.sh first" >&2; exit 1; }
queries=$data/queries/pairs_waymo_00000.npz
[ -f "$queries" ] || { queries=$work/queries/pairs_waymo_00000.npz; [ -f "$queries" ] ||
  "$bin" gen-data --style waymo --count 4096 --seed 3 --out "$work/queries"; }
paper=$work/paper.updict
[ -f "$paper" ] || "$bin" build-dict --synthetic-pairs 400000 --out "$paper" > "$work/paper_build.txt"

# median and best of the numbers on stdin
summary() { sort -n | awk '{v[NR] = $1} END {printf "%d %d\n", v[int((NR + 1) / 2)], v[NR]}'; }
run() { "$1" query-dict --dict "$2" --pairs "$queries" --repeat 20 --show 0 | grep -o 'retrieval_queries_per_cpu_s=[0-9]*' | cut -d= -f2; }
# "entry(score)" lists of every query, scores rounded to 4 decimals
results() { "$1" query-dict --dict "$2" --pairs "$queries" --show 4096 | grep '^query' |
  python3 -c "import re, sys
for line in sys.stdin: print(' '.join(f'{e}({float(s):.4f})' for e, s in re.findall(r'(\d+)\(([^)]*)\)', line)))"; }

echo "before: $(load)"
for name in world paper; do
  dict=${!name}
  : > "$work/$name.ours"; : > "$work/$name.baseline"
  for _ in $(seq "$rounds"); do
    run "$bin" "$dict" >> "$work/$name.ours"
    [ -z "$baseline" ] || run "$baseline" "$dict" >> "$work/$name.baseline"
  done
  read -r median best < <(summary < "$work/$name.ours")
  entries=$("$bin" query-dict --dict "$dict" --pairs "$queries" --show 0 | grep -o 'entries=[0-9]*' | cut -d= -f2)
  echo "$name ($entries entries): retrieval_queries_per_cpu_s=$median (median of $rounds; best $best) $(load)"
  if [ -n "$baseline" ]; then
    read -r base_median base_best < <(summary < "$work/$name.baseline")
    echo "$name baseline: retrieval_queries_per_cpu_s=$base_median (best $base_best);" \
      "speedup_vs_baseline=$(python3 -c "print(f'{$median / $base_median:.2f}')")"
    cmp -s <(results "$bin" "$dict") <(results "$baseline" "$dict") && same=yes || same=no
    echo "$name results_identical=$same"
  fi
done
