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
cat >"$work/probe.cpp" <<'CPP'
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <random>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>
using Clock = std::chrono::steady_clock;
static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
int main(int, char** argv) {
  const int fd = open(argv[1], O_RDONLY);
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0) { std::perror(argv[1]); return 1; }
  const size_t bytes = static_cast<size_t>(st.st_size), page = 4096, record = 1364;
  long sink = 0;
  auto t = Clock::now();
  auto* mapped = static_cast<const volatile char*>(mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0));
  for (size_t i = 0; i < bytes; i += page) sink += mapped[i];
  std::printf("mmap_touch_us_per_page=%.2f\n", since(t) / double(bytes / page) * 1e6);
  munmap(const_cast<char*>(mapped), bytes);
  const size_t anon = size_t{512} << 20;
  auto* fresh = static_cast<char*>(mmap(nullptr, anon, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  t = Clock::now();
  for (size_t i = 0; i < anon; i += page) fresh[i] = 1;
  std::printf("fresh_anon_us_per_page=%.2f\n", since(t) / double(anon / page) * 1e6);
  t = Clock::now();
  std::memset(fresh, 2, anon);
  std::printf("touched_memset_gb_per_s=%.2f\n", double(anon) / since(t) * 1e-9);
  munmap(fresh, anon);
  std::vector<char> buffer(size_t{4} << 20, 0);
  t = Clock::now();
  for (size_t offset = 0; offset < bytes;) {
    const ssize_t got = pread(fd, buffer.data(), buffer.size(), static_cast<off_t>(offset));
    if (got <= 0) break;
    offset += static_cast<size_t>(got);
    sink += buffer[0];
  }
  std::printf("pread_sequential_gb_per_s=%.2f\n", double(bytes) / since(t) * 1e-9);
  std::mt19937_64 rng(1);
  std::vector<size_t> offsets(200000);
  for (size_t& o : offsets) o = (rng() % (bytes / record - 1)) * record;
  std::sort(offsets.begin(), offsets.end());
  t = Clock::now();
  for (size_t i = 0; i < offsets.size(); ++i)
    sink += pread(fd, buffer.data() + (i % 1000) * record, record, static_cast<off_t>(offsets[i]));
  std::printf("pread_record_us=%.2f\n", since(t) / double(offsets.size()) * 1e6);
  return sink == 42 ? 2 : 0;  // keeps the reads
}
CPP
c++ -O2 -std=c++17 -o "$work/probe" "$work/probe.cpp"
cat "$file" >/dev/null  # into the page cache first: the build reads cached shards too
echo "file: $file ($(stat -c %s "$file") bytes), kernel $(uname -r)"
"$work/probe" "$file"
