#!/usr/bin/env bash
# `uniplanner bench gftm` runs a (tiny) pre-training step and ends with samples_per_s=<number>;
# `bench` lists its nested benchmarks and rejects bad sizes.
set -euo pipefail
bin=${UNIPLANNER_BIN:?}
"$bin" bench --help | grep -q "gftm"
out=$("$bin" bench gftm --batch 4 --hidden 8 --steps 2)
echo "$out"
echo "$out" | grep -Eq '^gflops=[0-9.]+$'
echo "$out" | tail -1 | grep -Eq '^samples_per_s=[0-9]+(\.[0-9]+)?$'
if "$bin" bench gftm --batch 0 > /dev/null 2>&1; then echo "batch 0 accepted" >&2; exit 1; fi
echo "ok"
