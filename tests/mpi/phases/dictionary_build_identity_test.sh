#!/usr/bin/env bash
# build-dict under mpirun: the dictionary file is byte-identical for 1 and 2 ranks, from pair .npz
# files (written by tests/reference/dictionary_reference.py), from the pair shards packed from
# them (and identical to the .npz-built file: same pairs in the same order) and from in-memory
# synthetic pairs; bad inputs (a NaN pair, no pairs, a mix of shards and .npz) end every rank
# with a clear error instead of a hang.
set -euo pipefail
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpirun=(mpirun --oversubscribe --allow-run-as-root --bind-to none)
python=/usr/bin/python3
reference="$UNIPLANNER_SOURCE_DIR/tests/reference/dictionary_reference.py"

"$python" "$reference" generate --pairs 6000 --files 3 --seed 4 --out "$work/pairs"
"$UNIPLANNER_BIN" pack "$work"/pairs/*.npz --out "$work/shards" --records-per-shard 2500 > /dev/null
for ranks in 1 2; do
  "${mpirun[@]}" -np $ranks "$UNIPLANNER_BIN" build-dict --pairs "$work"/pairs/*.npz --out "$work/files_$ranks.updict"
  "${mpirun[@]}" -np $ranks "$UNIPLANNER_BIN" build-dict --pairs "$work"/shards/*.shard --out "$work/shards_$ranks.updict"
  "${mpirun[@]}" -np $ranks "$UNIPLANNER_BIN" build-dict --synthetic-pairs 8000 --out "$work/synthetic_$ranks.updict"
done
cmp "$work/files_1.updict" "$work/files_2.updict"
cmp "$work/shards_1.updict" "$work/shards_2.updict"
cmp "$work/files_1.updict" "$work/shards_1.updict"
cmp "$work/synthetic_1.updict" "$work/synthetic_2.updict"
if cmp -s "$work/files_1.updict" "$work/synthetic_1.updict"; then
  echo "different inputs gave the same dictionary file" >&2
  exit 1
fi
"$UNIPLANNER_BIN" query-dict --dict "$work/files_2.updict" --pairs "$work/pairs/pairs_000.npz" --show 1 > "$work/query.txt"
grep -q "^query 0:" "$work/query.txt"

# A NaN in one pair file: every rank stops, the message names the file.
"$python" - "$work" <<'PY'
import sys, numpy as np
work = sys.argv[1]
with np.load(f"{work}/pairs/pairs_001.npz") as z:
    history, future, source = z["history"].copy(), z["future"], z["source"]
history[5, 3, 2] = np.nan
np.savez(f"{work}/nan.npz", history=history, future=future, source=source)
np.savez(f"{work}/empty.npz", history=np.zeros((0, 20, 5), np.float32), future=np.zeros((0, 80, 3), np.float32),
         source=np.zeros(0, np.int32))
PY
expect_failure() {  # expect_failure MESSAGE COMMAND...
  local message=$1
  shift
  if timeout 120 "$@" > "$work/out.txt" 2>&1; then
    echo "accepted bad input: $*" >&2
    exit 1
  fi
  if ! grep -q -- "$message" "$work/out.txt"; then
    echo "expected '$message' in:" >&2
    cat "$work/out.txt" >&2
    exit 1
  fi
}
expect_failure "nan.npz" "${mpirun[@]}" -np 2 "$UNIPLANNER_BIN" build-dict --pairs "$work/pairs/pairs_000.npz" "$work/nan.npz" --out "$work/bad.updict"
# A corrupt pair shard (one data byte flipped): every rank stops, the message names shard and records.
cp "$work/shards/pairs-00001.shard" "$work/corrupt.shard"
printf '\x7f' | dd of="$work/corrupt.shard" bs=1 seek=5000 conv=notrunc status=none
expect_failure "corrupt.shard: record 0..255 (block 0): checksum mismatch" "${mpirun[@]}" -np 2 "$UNIPLANNER_BIN" build-dict --pairs "$work/shards/pairs-00000.shard" "$work/corrupt.shard" --out "$work/bad.updict"
expect_failure "not both" "${mpirun[@]}" -np 2 "$UNIPLANNER_BIN" build-dict --pairs "$work/shards/pairs-00000.shard" "$work/empty.npz" --out "$work/bad.updict"
expect_failure "no pairs" "${mpirun[@]}" -np 2 "$UNIPLANNER_BIN" build-dict --pairs "$work/empty.npz" --out "$work/bad.updict"
head -c 1000 "$work/files_1.updict" > "$work/truncated.updict"
expect_failure "truncated" "$UNIPLANNER_BIN" query-dict --dict "$work/truncated.updict" --synthetic-queries 4
echo "1-rank and 2-rank dictionaries are byte-identical ($(stat -c %s "$work/files_1.updict") and $(stat -c %s "$work/synthetic_1.updict") bytes)"
