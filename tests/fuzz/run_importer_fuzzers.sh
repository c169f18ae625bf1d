#!/usr/bin/env bash
# Builds the importer libFuzzer targets (waymo_fuzz, lyft_fuzz) with clang (ASan + UBSan) straight
# from the sources they need, seeds them (tests/fuzz/importer_fuzz_seeds.cpp, plus the real test
# files' agents chunk and .zarray when ../shared/datasets is there) and runs each for a while.
#   tests/fuzz/run_importer_fuzzers.sh [seconds per target, default 180]
# Prints libFuzzer's final stats line per target; exit 1 on a crash.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-180}
out=build/fuzz_importers
datasets=${UNIPLANNER_DATASETS_DIR:-../shared/datasets}
rm -rf "$out"; mkdir -p "$out/gen"
protoc -I. --cpp_out="$out/gen" storage/importers/waymo_scenario.proto
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. -I"$out/gen" -I/usr/include/eigen3)
imp=storage/importers
clang++ "${flags[@]}" tests/fuzz/waymo_fuzz.cpp $imp/tfrecord_reader.cpp $imp/crc32c.cpp $imp/waymo_reader.cpp \
  $imp/recorded_pairs.cpp core/world/polyline.cpp "$out/gen/$imp/waymo_scenario.pb.cc" -lprotobuf-lite -lisal -o "$out/waymo_fuzz"
clang++ "${flags[@]}" tests/fuzz/lyft_fuzz.cpp $imp/zarr_array.cpp $imp/blosc_chunk.cpp $imp/lyft_records.cpp \
  storage/file_bytes.cpp -lblosc -o "$out/lyft_fuzz"
clang++ -std=c++20 -O1 -I. -I"$out/gen" tests/fuzz/importer_fuzz_seeds.cpp $imp/tfrecord_writer.cpp $imp/crc32c.cpp \
  $imp/lyft_records.cpp $imp/zarr_array.cpp $imp/blosc_chunk.cpp storage/file_bytes.cpp "$out/gen/$imp/waymo_scenario.pb.cc" \
  -lprotobuf-lite -lblosc -lisal -o "$out/importer_fuzz_seeds"
"$out/importer_fuzz_seeds" "$out"
if [ -d "$datasets/lyft/single_scene.zarr" ]; then
  { printf '\0'; cat "$datasets/lyft/single_scene.zarr/agents/.zarray"; } > "$out/corpus_lyft/real_zarray"
  { printf '\1'; cat "$datasets/lyft/single_scene.zarr/agents/1"; } > "$out/corpus_lyft/real_chunk"
fi

source tests/fuzz/run_targets.sh
run_fuzz_targets "$out" "$seconds" waymo lyft
exit $fuzz_status
