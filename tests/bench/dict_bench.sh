#!/usr/bin/env bash
# Dictionary benchmark (not a ctest): Algorithm 1 at paper scale and retrieval throughput.
#   tests/bench/dict_bench.sh        3.2 M pairs (DICT_BENCH_PAIRS to change) from the synthetic
#                                    world (core/world, `uniplanner gen-data`): Waymo-style and
#                                    Lyft-style pairs in the paper's Table 1 proportion (705,341 :
#                                    2,493,369), 200,000 per .npz file, packed into pair shards that
#                                    build-dict maps (DICT_BENCH_DIR keeps and reuses them)
# Prints build_seconds_2ranks=, build_speedup_2v1=, speedup_vs_sklearn= and
# retrieval_queries_per_s= (4,096 held-out world queries per batch, one thread), each with the
# load average.
#
# The baseline is tests/reference/dictionary_reference.py build: the same Algorithm 1 in numpy +
# scikit-learn on the same pairs (the very .npz files the shards were packed from), one thread
# (threadpoolctl), with the same settings as build-dict: bins floor(F / [2, 1, 0.02, 0.1, 0.1]);
# per bin of >= 2 pairs, KMeans(n_clusters=2, init="k-means++" with scikit-learn's 2 + ln(k)
# local trials as ours, n_init=1, algorithm="lloyd", max_iter=300, tol=1e-4) on the flattened
# histories and separately on the futures; the pair nearest to each centroid kept.
# speedup_vs_sklearn = its compute time (pairs already in memory) / our 2-rank end-to-end time
# (which includes mapping, checking and reading the shards, and the Table 1 motion statistics,
# which the baseline does not compute). speedup_vs_sklearn_per_cpu_second compares CPU times
# (ours: 1 rank, end to end), which a loaded machine distorts less. The 2-rank figures need two
# idle cores: on a loaded machine the ranks do not get two cores and build_speedup_2v1 says nothing.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${UNIPLANNER_BIN:-build/uniplanner}
pairs=${DICT_BENCH_PAIRS:-3200000}
work=${DICT_BENCH_DIR:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
mpirun=(mpirun --oversubscribe --allow-run-as-root --bind-to none)
field() { grep -o "^$1=[0-9.]*" | head -1 | cut -d= -f2; }
load() { echo "load average $(cut -d' ' -f1-3 /proc/loadavg) on $(getconf _NPROCESSORS_ONLN) cores"; }

echo "before: $(load)"
waymo=$(python3 -c "print(round($pairs * 705341 / (705341 + 2493369)))")
if [ ! -f "$work/pairs/done" ]; then  # the two styles in parallel (one core each)
  "$bin" gen-data --style waymo --count "$waymo" --seed 1 --pairs-per-file 200000 --out "$work/pairs" &
  "$bin" gen-data --style lyft --count $((pairs - waymo)) --seed 2 --pairs-per-file 200000 --out "$work/pairs"
  wait
  touch "$work/pairs/done"
fi
[ -f "$work/queries/pairs_waymo_00000.npz" ] ||  # held out: another world seed
  "$bin" gen-data --style waymo --count 4096 --seed 3 --out "$work/queries"
[ -f "$work/shards/pairs-00000.shard" ] || "$bin" pack "$work"/pairs/pairs_*.npz --out "$work/shards" --records-per-shard 200000

"${mpirun[@]}" -np 1 "$bin" build-dict --pairs "$work"/shards/pairs-*.shard --out "$work/one.updict" \
  --report "$work/table1" | tee "$work/one.txt"
echo "after the 1-rank build: $(load)"
"${mpirun[@]}" -np 2 "$bin" build-dict --pairs "$work"/shards/pairs-*.shard --out "$work/two.updict" | tee "$work/two.txt"
echo "after the 2-rank build: $(load)"
cmp "$work/one.updict" "$work/two.updict" && echo "dictionary_identical_1v2=yes"
/usr/bin/python3 tests/reference/dictionary_reference.py build "$work"/pairs/pairs_*.npz | tee "$work/sklearn.txt"
echo "after scikit-learn: $(load)"
"$bin" query-dict --dict "$work/two.updict" --pairs "$work/queries/pairs_waymo_00000.npz" --repeat 20 --show 0 | tee "$work/query.txt"

one=$(field build_seconds < "$work/one.txt")
two=$(field build_seconds < "$work/two.txt")
sklearn=$(field compute_seconds < "$work/sklearn.txt")
one_cpu=$(field cpu_seconds < "$work/one.txt")
sklearn_cpu=$(field compute_cpu_seconds < "$work/sklearn.txt")
echo "after: $(load) (engineers share this machine)"
echo "build_seconds_1rank=$one"
echo "build_seconds_2ranks=$two"
echo "build_speedup_2v1=$(python3 -c "print(f'{$one / $two:.2f}')")"
echo "sklearn_compute_seconds=$sklearn"
echo "speedup_vs_sklearn=$(python3 -c "print(f'{$sklearn / $two:.1f}')") (1 rank: $(python3 -c "print(f'{$sklearn / $one:.1f}')"))"
echo "build_cpu_seconds_1rank=$one_cpu sklearn_compute_cpu_seconds=$sklearn_cpu"
echo "speedup_vs_sklearn_per_cpu_second=$(python3 -c "print(f'{$sklearn_cpu / $one_cpu:.1f}')")"
echo "retrieval_queries_per_s=$(field retrieval_queries_per_s < "$work/query.txt") (wall clock, shared cores)"
echo "retrieval_queries_per_cpu_s=$(field retrieval_queries_per_cpu_s < "$work/query.txt") (per second of the process's CPU time)"
echo "table1: $work/table1.md"
