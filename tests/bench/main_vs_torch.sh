#!/usr/bin/env bash
# UniPlanner phase-II training step (forward, L_Main, backward, AdamW; dropout on), native vs the PyTorch
# reference network (tests/reference/uniplanner_reference.py), same preset, batch and threads,
# run one after the other in this script:
#   tests/bench/main_vs_torch.sh [--config paper|tiny] [--batch B] [--steps N] [--threads T]
# Prints both runs' figures, the CPU-time ratio (steadier when the machine is shared) and
# speedup_vs_torch=<native samples/s ÷ torch samples/s, wall clock> last.
# The machine may be shared: read the ratios, not the absolute figures.
set -euo pipefail
cd "$(dirname "$0")/../.."
config=paper batch=32 steps=2 threads=1
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config=$2; shift 2 ;;
    --batch) batch=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
bin=${UNIPLANNER_BIN:-build/uniplanner}
args=(--config "$config" --batch "$batch" --steps "$steps" --threads "$threads")

echo "== native: $bin bench main ${args[*]}"
native=$("$bin" bench main "${args[@]}")
echo "$native"

echo "== torch $(/usr/bin/python3 -c 'import torch; print(torch.__version__)'): uniplanner_reference.py bench ${args[*]}"
torch_out=$(OMP_NUM_THREADS=$threads MKL_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads \
  /usr/bin/python3 tests/reference/uniplanner_reference.py bench "${args[@]}")
echo "$torch_out"

value() { echo "$1" | sed -n "s/^$2=//p" | tail -1; }
ratio() { /usr/bin/python3 -c "print(f'{$1 / $2:.2f}')"; }
echo "native_parameters=$(value "$native" parameters) torch_parameters=$(value "$torch_out" parameters)"
echo "native_peak_rss_mb=$(value "$native" peak_rss_mb) torch_peak_rss_mb=$(value "$torch_out" peak_rss_mb)"
echo "speedup_vs_torch_cpu_time=$(ratio "$(value "$native" cpu_samples_per_s)" "$(value "$torch_out" cpu_samples_per_s)")"
echo "speedup_vs_torch=$(ratio "$(value "$native" samples_per_s)" "$(value "$torch_out" samples_per_s)")"
