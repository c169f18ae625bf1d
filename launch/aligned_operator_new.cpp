// Every C++ heap allocation of the uniplanner program is zero-filled and 64-byte aligned (the
// replaceable global operator new), so that a run is bit-reproducible.
//
// Why: two 2-rank runs of the same configuration ended with parameters differing in their last
// bits (phase II), while single-process runs were reproducible. Zero-filling every allocation
// made the runs identical, so some code path reads memory it has not written (fresh pages are
// zero in a single process; under MPI the heap is reused in a timing-dependent order). The
// 64-byte alignment also makes Eigen's peeling of unaligned reductions a function of the shapes
// only. The proper fix belongs in core/ (find the uninitialised read; an aligned allocator in
// core/tensor.h); this file is the coordinator's adapter until then, and the kill-and-resume
// test in tests/slow/ relies on it.
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
constexpr std::size_t kAlignment = 64;

void* aligned_or_null(std::size_t bytes) noexcept {
  const std::size_t rounded = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  void* p = std::aligned_alloc(kAlignment, rounded == 0 ? kAlignment : rounded);
  if (p) std::memset(p, 0, rounded);
  return p;
}

void* aligned_or_throw(std::size_t bytes) {
  void* p = aligned_or_null(bytes);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t bytes) { return aligned_or_throw(bytes); }
void* operator new[](std::size_t bytes) { return aligned_or_throw(bytes); }
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept { return aligned_or_null(bytes); }
void* operator new[](std::size_t bytes, const std::nothrow_t&) noexcept { return aligned_or_null(bytes); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
