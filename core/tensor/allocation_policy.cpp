#include "core/tensor/allocation_policy.h"

#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace up {

bool keep_freed_memory_for_reuse() {
#if defined(__GLIBC__)
  // Every block comes from the heap (never mmap), and free() never returns the heap top.
  const bool heap = mallopt(M_MMAP_MAX, 0) == 1;
  const bool no_trim = mallopt(M_TRIM_THRESHOLD, -1) == 1;
  return heap && no_trim;
#else
  return false;
#endif
}

}  // namespace up
