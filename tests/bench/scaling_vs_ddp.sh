#!/usr/bin/env bash
# Data-parallel scaling of the GFTM pre-training step (paper size, d = 256), ours against PyTorch
# DDP on the same machine, same model, batch per rank and thread count, run side by side:
# per round, 1 rank and 2 ranks of `uniplanner bench gftm` (mpirun, as tests/bench/scaling.sh)
# and 1 process and 2 DDP processes over gloo (tests/bench/ddp_gftm.py); ROUNDS rounds, medians.
# Prints the samples/s of each, then
#   scaling_2v1=        ours: 2 ranks' global samples/s / 1 rank's
#   ddp_scaling_2v1=    DDP's, the same ratio
#   speedup_vs_ddp=     ours / DDP's global samples/s, both with 2 ranks
# A benchmark, not a test: it asserts nothing.
#   tests/bench/scaling_vs_ddp.sh
#   BATCH=250 STEPS=4 ROUNDS=3 tests/bench/scaling_vs_ddp.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${UNIPLANNER_BIN:-build/uniplanner}
BATCH=${BATCH:-500}
HIDDEN=${HIDDEN:-256}
STEPS=${STEPS:-4}
WARMUP=${WARMUP:-2}
ROUNDS=${ROUNDS:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
[[ -x $BIN ]] || { echo "build $BIN first: cmake --build build --target uniplanner"; exit 1; }

ours_args=(bench gftm --batch "$BATCH" --hidden "$HIDDEN" --steps "$STEPS" --warmup "$WARMUP" --sync-rounds 1)
ddp_args=(--batch "$BATCH" --hidden "$HIDDEN" --steps "$STEPS" --warmup "$WARMUP")
samples() { sed -n 's/^samples_per_s=//p' <<<"$1" | tail -1; }
median() { python3 -c 'import sys,statistics; print(round(statistics.median(float(x) for x in sys.argv[1:]), 1))' "$@"; }
ratio() { python3 -c "print(f'{$1 / $2:.3f}')"; }

echo "machine: $(getconf _NPROCESSORS_ONLN) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "torch $(/usr/bin/python3 -c 'import torch; print(torch.__version__)'), batch per rank $BATCH, hidden $HIDDEN, $STEPS timed steps after $WARMUP, $ROUNDS rounds"
ours1=() ours2=() ddp1=() ddp2=()
for round in $(seq "$ROUNDS"); do
  ours1+=("$(samples "$("$BIN" "${ours_args[@]}")")")
  ours2+=("$(samples "$(mpirun -np 2 --bind-to none --mca mpi_yield_when_idle 1 "$BIN" "${ours_args[@]}")")")
  ddp1+=("$(samples "$(/usr/bin/python3 tests/bench/ddp_gftm.py --world 1 "${ddp_args[@]}")")")
  ddp2+=("$(samples "$(/usr/bin/python3 tests/bench/ddp_gftm.py --world 2 "${ddp_args[@]}")")")
  echo "round $round: ours 1 rank ${ours1[-1]}, 2 ranks ${ours2[-1]} | DDP 1 process ${ddp1[-1]}, 2 processes ${ddp2[-1]} samples/s"
done
o1=$(median "${ours1[@]}"); o2=$(median "${ours2[@]}"); d1=$(median "${ddp1[@]}"); d2=$(median "${ddp2[@]}")
echo "samples_per_s ours_1rank=$o1 ours_2ranks=$o2 ddp_1process=$d1 ddp_2processes=$d2"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "scaling_2v1=$(ratio "$o2" "$o1")"
echo "ddp_scaling_2v1=$(ratio "$d2" "$d1")"
echo "speedup_vs_ddp=$(ratio "$o2" "$d2")"
