#!/usr/bin/env bash
# Smoke test of `uniplanner bench main` and tests/bench/main_vs_torch.sh at the tiny preset: both
# run, print their figures, and end with the line the README promises (no timing is asserted).
set -euo pipefail
out=$("$UNIPLANNER_BIN" bench main --config tiny --batch 2 --steps 1)
echo "$out"
echo "$out" | tail -1 | grep -Eq '^samples_per_s=[0-9.]+$'
echo "$out" | grep -Eq '^parameters=10466$'
if "$UNIPLANNER_BIN" bench main --config huge --batch 2 2> /tmp/bench_main_err.$$; then
  echo "an unknown preset must fail" >&2; exit 1
fi
grep -q "unknown model config preset 'huge'" /tmp/bench_main_err.$$ && rm -f /tmp/bench_main_err.$$
if /usr/bin/python3 -c 'import torch' 2> /dev/null; then
  ratio=$(UNIPLANNER_BIN="$UNIPLANNER_BIN" bash "$UNIPLANNER_SOURCE_DIR/tests/bench/main_vs_torch.sh" \
          --config tiny --batch 2 --steps 1 | tail -1)
  echo "$ratio"
  echo "$ratio" | grep -Eq '^speedup_vs_torch=[0-9.]+$'
fi
