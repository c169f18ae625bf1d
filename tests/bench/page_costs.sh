#!/usr/bin/env bash
# What bringing data into memory costs on this machine: the floor under build-dict, which must get
# every pair record (1,364 bytes) of its bins into its address space.
#   tests/bench/page_costs.sh FILE        FILE: a large file already in the page cache, e.g. a shard
#                                         of dict_bench.sh (DICT_BENCH_DIR/shards/pairs-00003.shard)
# Prints, for FILE's bytes:
#   mmap_touch_us_per_page=      first read of each 4 KB page of a fresh read-only mapping
#   fresh_anon_us_per_page=      first write of each 4 KB page of fresh anonymous memory (512 MiB)
#   touched_memset_gb_per_s=     writing the same memory again, once it is mapped
#   pread_sequential_gb_per_s=   pread into one reused 4 MiB buffer (no new pages)
#   pread_record_us=             one pread of a 1,364-byte record at sorted random offsets
# A benchmark, not a test: it asserts nothing.
set -euo pipefail
file=${1:?usage: tests/bench/page_costs.sh FILE}
[[ -r $file ]] || { echo "page_costs.sh: cannot read $file"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
c++ -O2 -std=c++17 -o "$work/probe" "$(dirname "$0")/page_costs_probe.cpp"
cat "$file" >/dev/null  # into the page cache first: the build reads cached shards too
echo "file: $file ($(stat -c %s "$file") bytes), kernel $(uname -r)"
"$work/probe" "$file"
