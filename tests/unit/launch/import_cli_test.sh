#!/usr/bin/env bash
# `uniplanner import` end to end on the real test files of ../shared/datasets (skipped, saying
# so, when absent): the same input gives the same bytes, numpy reads the pairs, a shard can be
# written instead, analyze reads the result, and a bad input fails naming the file.
set -euo pipefail
bin=${UNIPLANNER_BIN:?}
datasets=${UNIPLANNER_DATASETS_DIR:-${UNIPLANNER_SOURCE_DIR:?}/../shared/datasets}
lyft=$datasets/lyft/single_scene.zarr
waymo=$datasets/waymo/motion_data_one_scenario.tfrecord
if [ ! -d "$lyft" ] || [ ! -f "$waymo" ]; then
  echo "SKIP: real dataset files absent under $datasets (set UNIPLANNER_DATASETS_DIR)"; exit 0
fi
work=${UNIPLANNER_BUILD_DIR:?}/test_scratch/import_cli
rm -rf "$work"; mkdir -p "$work"

"$bin" import --format lyft --in "$lyft" --out "$work/lyft_a.npz" > "$work/lyft.txt"
"$bin" import --format lyft --in "$lyft" --out "$work/lyft_b.npz" > /dev/null
cmp "$work/lyft_a.npz" "$work/lyft_b.npz"
grep -q "1 scenes, 1654 tracks" "$work/lyft.txt"
"$bin" import --format lyft --in "$lyft" --out "$work/lyft.shard" --stride 10 > /dev/null
[ -s "$work/lyft.shard" ]
/usr/bin/python3 - "$work/lyft_a.npz" <<'PY'
import sys, numpy as np
z = np.load(sys.argv[1])
h, f, s = z["history"], z["future"], z["source"]
assert h.shape[1:] == (20, 5) and f.shape[1:] == (80, 3) and len(h) == len(f) == len(s) > 149, h.shape
assert set(np.unique(s)) == {3} and np.isfinite(h).all() and np.isfinite(f).all()
assert np.abs(h[:, 19, :3]).max() < 1e-5  # t0 is the origin of the agent frame
PY

"$bin" import --format waymo --in "$waymo" --out "$work/waymo.npz" > "$work/waymo.txt"
grep -q "1 records (scenarios), 83 tracks (13 not vehicles, 70 vehicles in logs shorter than 100 steps)" "$work/waymo.txt"

"$bin" analyze "$work/lyft_a.npz" --out "$work/report" > /dev/null
grep -q "lyft" "$work/report/motion_report.md"

if "$bin" import --format waymo --in "$lyft/agents/0" --out "$work/bad.npz" 2> "$work/err.txt"; then
  echo "a blosc chunk read as a TFRecord did not fail" >&2; exit 1
fi
grep -q "agents/0: record 0 at offset 0" "$work/err.txt"
echo ok
