#!/bin/bash
# Benchmark (not a timed test): one TransformerEncoderLayer(D, H, F, gelu, post-norm) forward +
# backward step, native vs torch.nn on one thread, side by side. Prints both times, the GFLOP/s
# and speedup_vs_torch=<x> last. Times are process CPU time: the machine may be shared.
#   usage: tests/bench/encoder_layer_vs_torch.sh [BATCH] [TOKENS] [D] [HEADS] [FFN] [STEPS]
# Needs build/libuniplanner_core.a (cmake --build build --target uniplanner_core).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
build_dir="${UNIPLANNER_BUILD_DIR:-$source_dir/build}"
batch=${1:-8} tokens=${2:-236} d=${3:-256} heads=${4:-8} ffn=${5:-1024} steps=${6:-5}

driver="$build_dir/encoder_layer_bench"
g++ -std=c++20 -O3 -march=native -DNDEBUG -I"$source_dir" -I/usr/include/eigen3 \
  "$here/encoder_layer_bench.cpp" "$build_dir/libuniplanner_core.a" -o "$driver"

native=$("$driver" "$batch" "$tokens" "$d" "$heads" "$ffn" "$steps" | sed -n 's/ms_per_step=//p')
torch=$(/usr/bin/python3 "$here/encoder_layer_vs_torch.py" "$batch" "$tokens" "$d" "$heads" \
  "$ffn" "$steps" | sed -n 's/ms_per_step=//p')

# forward FLOPs: in_proj 6ND², attention 4BT²D, out_proj 2ND², FFN 4NDF; backward ≈ 2x forward
gflop=$(awk -v b="$batch" -v t="$tokens" -v d="$d" -v f="$ffn" 'BEGIN {
  n = b * t; print 3 * (8 * n * d * d + 4 * b * t * t * d + 4 * n * d * f) / 1e9 }')
echo "shape: batch=$batch tokens=$tokens d_model=$d heads=$heads ffn=$ffn, 1 thread, $steps steps"
echo "native_ms_per_step=$native native_gflops=$(awk -v g="$gflop" -v ms="$native" 'BEGIN {printf "%.1f", g / (ms / 1e3)}')"
echo "torch_ms_per_step=$torch torch_gflops=$(awk -v g="$gflop" -v ms="$torch" 'BEGIN {printf "%.1f", g / (ms / 1e3)}')"
echo "speedup_vs_torch=$(awk -v a="$torch" -v b="$native" 'BEGIN {printf "%.2f", a / b}')"
