#!/usr/bin/env bash
# Data-parallel scaling of the GFTM pre-training step (paper size, d = 256) on this machine.
#
# Prints, from runs interleaved side by side (1 rank, two independent 1-rank processes at once,
# 2 ranks, 2 ranks with --split-wait, 2 ranks without overlap, repeated ROUNDS times; medians),
# with the SAME per-rank batch:
#   scaling_2v1=             global samples/s of 2 ranks / samples/s of 1 rank (target >= 1.9), both
#                            plain runs of the trainer's step (no measuring barrier)
#   independent_2x1=         the ceiling the hardware allows: two 1-rank processes started at the
#                            same time (no MPI between them), their summed samples/s / 1 rank's;
#                            scaling_vs_independent= is 2 ranks' samples/s / theirs
#   step parts               forward, backward, sync, optimizer seconds per step (medians), of the
#                            1-rank run, the independent pair and each rank of the 2-rank run: the
#                            part that grows from 1 rank to 2 is where the scaling is lost;
#                            reducer_cpu = CPU time of the reduction thread per step (taken from
#                            the compute core)
#   exposed_comm_fraction=   time a 2-rank step waits on communication / step time (target <= 0.03);
#                            the runs use --split-wait, so a timed barrier before the sync absorbs
#                            the ranks' compute imbalance first (printed as imbalance_fraction=)
#   allreduce_efficiency=    trainer gradient-sync bandwidth / raw MPI_Allreduce of the same bytes
#                            (target >= 0.90), measured side by side inside the 2-rank run
# and, for context, the no-overlap run's exposed fraction. A benchmark, not a test: it asserts
# nothing. The machine is shared (see the load average printed first): 2 ranks need both cores.
# mpirun runs with mpi_yield_when_idle=1: a rank waiting in MPI yields its core instead of
# spinning, which on a machine with more runnable processes than cores is what keeps a waiting
# rank from starving the rank it waits for (without it a 3.4 MB all-reduce took 30-70 ms here).
#
#   tests/bench/scaling.sh                       defaults below
#   BATCH=250 STEPS=4 ROUNDS=3 tests/bench/scaling.sh
#   BIND=core tests/bench/scaling.sh             each rank (and its reduction thread) on its own core
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${UNIPLANNER_BIN:-build/uniplanner}
BATCH=${BATCH:-500}     # per rank: 2 ranks x 500 = the paper's global batch of 1000
HIDDEN=${HIDDEN:-256}
STEPS=${STEPS:-4}
WARMUP=${WARMUP:-2}
ROUNDS=${ROUNDS:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
[[ -x $BIN ]] || { echo "build $BIN first: cmake --build build --target uniplanner"; exit 1; }

mpi_args=(-np 2 --bind-to "${BIND:-none}" --mca mpi_yield_when_idle 1)
step_args=(bench gftm --batch "$BATCH" --hidden "$HIDDEN" --steps "$STEPS" --warmup "$WARMUP"
           --bucket-mb "${BUCKET_MB:-1}")
bench_args=("${step_args[@]}" --sync-rounds "${SYNC_ROUNDS:-60}")
field() { sed -n "s/^$1=//p" <<<"$2" | tail -1; }
median() { python3 -c 'import sys,statistics; print(round(statistics.median(float(x) for x in sys.argv[1:]), 6))' "$@"; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) (shared by other work)"
echo "bucket_mb=${BUCKET_MB:-1} (BUCKET_MB=4 tests/bench/scaling.sh for one bucket of the 3.4 MB), bind-to ${BIND:-none}"
echo "config: batch per rank $BATCH, hidden $HIDDEN, $STEPS timed steps after $WARMUP, $ROUNDS rounds"
parts=$(mktemp -d)
trap 'rm -rf "$parts"' EXIT
one=() indep=() two=() exposed=() imbalance=() efficiency=() exposed_no_overlap=()
for round in $(seq "$ROUNDS"); do
  out1=$("$BIN" "${bench_args[@]}")
  "$BIN" "${step_args[@]}" >"$parts/a" & "$BIN" "${step_args[@]}" >"$parts/b"; wait
  plain2=$(mpirun "${mpi_args[@]}" "$BIN" "${step_args[@]}" --sync-rounds 1)
  grep '^step_parts' <<<"$out1" >>"$parts/1rank"
  grep -h '^step_parts' "$parts/a" "$parts/b" >>"$parts/independent"
  grep '^step_parts' <<<"$plain2" >>"$parts/2ranks"
  out2=$(mpirun "${mpi_args[@]}" "$BIN" "${bench_args[@]}" --split-wait)
  out3=$(mpirun "${mpi_args[@]}" "$BIN" "${bench_args[@]}" --split-wait --no-overlap)
  one+=("$(field samples_per_s "$out1")")
  indep+=("$(python3 -c 'import sys; print(f"{float(sys.argv[1]) + float(sys.argv[2]):.1f}")' \
             "$(field samples_per_s "$(cat "$parts/a")")" "$(field samples_per_s "$(cat "$parts/b")")")")
  two+=("$(field samples_per_s "$plain2")")
  exposed+=("$(field exposed_comm_fraction "$out2")")
  imbalance+=("$(field imbalance_fraction "$out2")")
  efficiency+=("$(field allreduce_efficiency "$out2")")
  exposed_no_overlap+=("$(field exposed_comm_fraction "$out3")")
  echo "round $round: 1 rank ${one[-1]} samples/s | independent pair ${indep[-1]} | 2 ranks ${two[-1]} samples/s," \
       "exposed ${exposed[-1]}, imbalance ${imbalance[-1]}, efficiency ${efficiency[-1]} | no overlap: exposed ${exposed_no_overlap[-1]}"
done
echo "2-rank run details (last round):"
grep -E "^(world_size|buckets|gradient_bytes|seconds_per_step|sync_|raw_allreduce)" <<<"$out2" | sed 's/^/  /'
echo "step parts, seconds per step (medians over rounds; step = wall time of the whole step):"
python3 - "$parts" <<'PY'
import re, statistics, sys
def parts(path, rank=None):
    rows = [dict(re.findall(r"(\w+)=([\d.]+)", line)) for line in open(path)]
    rows = [r for r in rows if rank is None or r["rank"] == str(rank)]
    return {k: statistics.median(float(r[k]) for r in rows) for k in keys}
keys = ("forward", "backward", "sync", "optimizer", "step", "reducer_cpu")
d = sys.argv[1]
columns = [("1 rank", parts(f"{d}/1rank")), ("independent", parts(f"{d}/independent")),
           ("2 ranks r0", parts(f"{d}/2ranks", 0)), ("2 ranks r1", parts(f"{d}/2ranks", 1))]
print("  %-10s" % "part" + "".join("%13s" % name for name, _ in columns) + "   2r0/1 indep/1")
for key in keys:
    one, ind, r0 = columns[0][1][key], columns[1][1][key], columns[2][1][key]
    ratio = lambda x: "%7.3f" % (x / one) if one > 0 else "      -"
    print("  %-10s" % key + "".join("%13.6f" % c[key] for _, c in columns) + f"   {ratio(r0)} {ratio(ind)}")
PY
s1=$(median "${one[@]}"); si=$(median "${indep[@]}"); s2=$(median "${two[@]}")
echo "samples_per_s_1rank=$s1"
echo "samples_per_s_independent_pair=$si"
echo "samples_per_s_2ranks=$s2"
echo "exposed_comm_fraction_no_overlap=$(median "${exposed_no_overlap[@]}")"
echo "imbalance_fraction=$(median "${imbalance[@]}")"
python3 -c "print(f'independent_2x1={$si / $s1:.3f}')"
python3 -c "print(f'scaling_vs_independent={$s2 / $si:.3f}')"
python3 -c "print(f'scaling_2v1={$s2 / $s1:.3f}')"
echo "exposed_comm_fraction=$(median "${exposed[@]}")"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "allreduce_efficiency=$(median "${efficiency[@]}")"
