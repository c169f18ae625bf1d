#!/usr/bin/env bash
# Dictionary benchmark (not a ctest): Algorithm 1 at paper scale and retrieval throughput.
#   tests/bench/dict_bench.sh                    3.2 M pairs (DICT_BENCH_PAIRS to change), 16 files
# Prints build_seconds_2ranks=, build_speedup_2v1=, retrieval_queries_per_s= (4,096 queries per
# batch, one thread) and speedup_vs_sklearn= (the numpy + scikit-learn reference of
# tests/reference/dictionary_reference.py on the same pair files, one thread, run side by side).
# The speed-up compares compute time (binning + clustering, pairs already in memory) for both;
# build_seconds_* are end to end. The machine is shared: the load average is printed with them.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${UNIPLANNER_BIN:-build/uniplanner}
pairs=${DICT_BENCH_PAIRS:-3200000}
files=${DICT_BENCH_FILES:-16}
work=${DICT_BENCH_DIR:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
mpirun=(mpirun --oversubscribe --allow-run-as-root --bind-to none)
field() { grep -o "^$1=[0-9.]*" | head -1 | cut -d= -f2; }

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg) on $(getconf _NPROCESSORS_ONLN) cores"
[ -f "$work/pairs/pairs_000.npz" ] ||
  /usr/bin/python3 tests/reference/dictionary_reference.py generate --pairs "$pairs" --files "$files" --out "$work/pairs"

"${mpirun[@]}" -np 1 "$bin" build-dict --pairs "$work"/pairs/*.npz --out "$work/one.updict" | tee "$work/one.txt"
"${mpirun[@]}" -np 2 "$bin" build-dict --pairs "$work"/pairs/*.npz --out "$work/two.updict" | tee "$work/two.txt"
cmp "$work/one.updict" "$work/two.updict" && echo "dictionary_identical_1v2=yes"
/usr/bin/python3 tests/reference/dictionary_reference.py build "$work"/pairs/*.npz | tee "$work/sklearn.txt"
"$bin" query-dict --dict "$work/two.updict" --synthetic-queries 4096 --repeat 20 --show 0 | tee "$work/query.txt"

one=$(field build_seconds < "$work/one.txt")
two=$(field build_seconds < "$work/two.txt")
two_compute=$(field compute_seconds < "$work/two.txt")
sklearn=$(field compute_seconds < "$work/sklearn.txt")
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg) on $(getconf _NPROCESSORS_ONLN) cores (8 engineers share this machine)"
echo "build_seconds_1rank=$one"
echo "build_seconds_2ranks=$two"
echo "build_speedup_2v1=$(python3 -c "print(f'{$one / $two:.2f}')")"
echo "sklearn_compute_seconds=$sklearn uniplanner_compute_seconds_2ranks=$two_compute"
echo "speedup_vs_sklearn=$(python3 -c "print(f'{$sklearn / $two_compute:.1f}')")"
echo "retrieval_queries_per_s=$(field retrieval_queries_per_s < "$work/query.txt")"
