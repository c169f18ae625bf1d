// The probe of tests/bench/page_costs.sh: what the first touch of memory, and pread, cost here.
//   page_costs_probe FILE    FILE should already be in the page cache
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
constexpr size_t kPage = 4096;
constexpr size_t kRecord = 1364;  // one pair record: 341 float32
long sink = 0;                    // keeps the reads

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// First read of every page of a fresh read-only mapping of the file.
void mmap_touch(int fd, size_t bytes) {
  const auto t = Clock::now();
  auto* mapped = static_cast<const volatile char*>(mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0));
  for (size_t i = 0; i < bytes; i += kPage) sink += mapped[i];
  std::printf("mmap_touch_us_per_page=%.2f\n", seconds_since(t) / double(bytes / kPage) * 1e6);
  munmap(const_cast<char*>(mapped), bytes);
}

// First write of every page of fresh anonymous memory, then writing it again.
void fresh_memory() {
  const size_t bytes = size_t{512} << 20;
  auto* fresh = static_cast<char*>(mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  auto t = Clock::now();
  for (size_t i = 0; i < bytes; i += kPage) fresh[i] = 1;
  std::printf("fresh_anon_us_per_page=%.2f\n", seconds_since(t) / double(bytes / kPage) * 1e6);
  t = Clock::now();
  std::memset(fresh, 2, bytes);
  std::printf("touched_memset_gb_per_s=%.2f\n", double(bytes) / seconds_since(t) * 1e-9);
  munmap(fresh, bytes);
}

// The whole file through one reused buffer (no new pages).
void pread_sequential(int fd, size_t bytes, std::vector<char>& buffer) {
  const auto t = Clock::now();
  for (size_t offset = 0; offset < bytes;) {
    const ssize_t got = pread(fd, buffer.data(), buffer.size(), static_cast<off_t>(offset));
    if (got <= 0) break;
    offset += static_cast<size_t>(got);
    sink += buffer[0];
  }
  std::printf("pread_sequential_gb_per_s=%.2f\n", double(bytes) / seconds_since(t) * 1e-9);
}

// One pread per record, at sorted random record offsets.
void pread_records(int fd, size_t bytes, std::vector<char>& buffer) {
  std::mt19937_64 rng(1);
  std::vector<size_t> offsets(200000);
  for (size_t& o : offsets) o = (rng() % (bytes / kRecord - 1)) * kRecord;
  std::sort(offsets.begin(), offsets.end());
  const auto t = Clock::now();
  for (size_t i = 0; i < offsets.size(); ++i)
    sink += pread(fd, buffer.data() + (i % 1000) * kRecord, kRecord, static_cast<off_t>(offsets[i]));
  std::printf("pread_record_us=%.2f\n", seconds_since(t) / double(offsets.size()) * 1e6);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: page_costs_probe FILE\n");
    return 1;
  }
  const int fd = open(argv[1], O_RDONLY);
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0) {
    std::perror(argv[1]);
    return 1;
  }
  const size_t bytes = static_cast<size_t>(st.st_size);
  std::vector<char> buffer(size_t{4} << 20, 0);  // 4 MiB, touched once here
  mmap_touch(fd, bytes);
  fresh_memory();
  pread_sequential(fd, bytes, buffer);
  pread_records(fd, bytes, buffer);
  return sink == 42 ? 2 : 0;
}
