#!/usr/bin/env bash
# gen-data, pack and analyze end to end on small synthetic data: same seed gives the same bytes,
# numpy reads the output, analyze writes every report with all four motion types present, and
# bad input gives a clear error (non-zero exit, file named) instead of a crash.
set -euo pipefail
bin=${UNIPLANNER_BIN:?}
work=${UNIPLANNER_BUILD_DIR:?}/test_scratch/data_cli
rm -rf "$work"; mkdir -p "$work"
"$bin" gen-data --style nuplan --count 20 --seed 5 --out "$work/a" > /dev/null
"$bin" gen-data --style nuplan --count 20 --seed 5 --out "$work/b" > /dev/null
diff -r "$work/a" "$work/b"
"$bin" gen-data --style waymo --count 3000 --seed 5 --out "$work/waymo" --pairs-per-file 1000 --compressed > /dev/null
"$bin" gen-data --style lyft --count 3000 --seed 5 --out "$work/lyft" > /dev/null
[ "$(ls "$work/waymo" | wc -l)" = 3 ]
/usr/bin/python3 - "$work" <<'PY'
import sys, glob, numpy as np
w = sys.argv[1]
z = np.load(sorted(glob.glob(f"{w}/waymo/*.npz"))[0])
assert z["history"].shape == (1000, 20, 5) and z["future"].shape == (1000, 80, 3), z["history"].shape
assert set(np.unique(z["source"])) == {2}
s = np.load(sorted(glob.glob(f"{w}/a/*.npz"))[0])
assert s["lanes"].shape == (40, 50, 7) and str(s["map_name"]) == "synthetic_nuplan"
PY
"$bin" analyze "$work/a" "$work/waymo" "$work/lyft" --out "$work/report" > /dev/null
for f in motion_report.md motion_distribution.csv motion_transitions.csv motion_distribution.svg \
         transitions_nuplan.svg transitions_waymo.svg transitions_lyft.svg; do
  [ -s "$work/report/$f" ] || { echo "missing $f" >&2; exit 1; }
done
for ds in waymo lyft; do  # all four history classes present, turns rarer than forward
  awk -F, -v ds=$ds '$1==ds && $2=="history" { c[$3]=$4 } END {
    if (c["Stationary"]<1 || c["Forward"]<1 || c["Left Turn"]<1 || c["Right Turn"]<1) exit 1;
    if (c["Left Turn"]>=c["Forward"] || c["Right Turn"]>=c["Forward"]) exit 1 }' "$work/report/motion_distribution.csv"
done
python3 -c "import xml.dom.minidom,sys; [xml.dom.minidom.parse(f) for f in sys.argv[1:]]" "$work"/report/*.svg
"$bin" pack "$work/waymo" "$work/a" --out "$work/shards" > /dev/null
"$bin" loader-bench "$work/shards/pairs-00000.shard" --batch 100 --epochs 1 | grep -q "^samples_per_s="
# Bad input: a clear error naming the file, never a crash.
mkdir -p "$work/empty"
head -c 1000 "$(ls "$work"/a/*.npz | head -1)" > "$work/cut.npz"
for args in "analyze $work/empty" "analyze $work/cut.npz" "pack $work/cut.npz --out $work/x" "loader-bench $work/cut.npz"; do
  set +e; out=$("$bin" $args 2>&1); rc=$?; set -e
  [ $rc -eq 1 ] || { echo "'$args' exited $rc: $out" >&2; exit 1; }
  echo "$out" | grep -qE "empty|cut.npz" || { echo "'$args' did not name the input: $out" >&2; exit 1; }
done
echo ok
