#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) straight from the sources they need and
# runs each for a while on a seed corpus of valid files made by uniplanner itself.
#   tests/fuzz/run_fuzzers.sh [seconds per target, default 180]
# Prints libFuzzer's final stats line (executions, exec/s) per target; exit 1 on a crash.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-180}
out=build/fuzz
mkdir -p "$out"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. -I/usr/include/eigen3)
core=(core/tensor/tensor.cpp core/data/scene.cpp core/data/pair_batch.cpp core/data/trajectory_pair.cpp)
npz=(storage/npy.cpp storage/zip_archive.cpp storage/npz.cpp storage/file_bytes.cpp storage/scene_npz.cpp storage/pair_npz.cpp)
clang++ "${flags[@]}" tests/fuzz/npz_fuzz.cpp "${core[@]}" "${npz[@]}" -lz -o "$out/npz_fuzz"
clang++ "${flags[@]}" tests/fuzz/shard_fuzz.cpp "${core[@]}" storage/shard.cpp storage/crc32.cpp -lz -lisal -o "$out/shard_fuzz"

# Seed corpora: a generated scene and pair file (stored and deflated), and small shards.
bin=build/uniplanner
rm -rf "$out/corpus_npz" "$out/corpus_shard" "$out/seed_data"
mkdir -p "$out/corpus_npz" "$out/corpus_shard"
"$bin" gen-data --style nuplan --count 1 --seed 1 --out "$out/seed_data" --compressed > /dev/null
"$bin" gen-data --style waymo --count 3 --seed 1 --out "$out/seed_data" --pairs-per-file 3 > /dev/null
cp "$out"/seed_data/*.npz "$out/corpus_npz/"
"$bin" pack "$out"/seed_data/pairs_waymo_00000.npz --out "$out/seed_shard" > /dev/null
cp "$out"/seed_shard/*.shard "$out/corpus_shard/"

source tests/fuzz/run_targets.sh
run_fuzz_targets "$out" "$seconds" npz shard
exit $fuzz_status
