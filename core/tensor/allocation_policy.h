// Process-wide allocation policy for training and benchmarks.
//
// Every forward/backward step allocates the same large activation tensors (an encoder layer at
// B = 8, 236 tokens: 14 MB attention weights, 7.7 MB FFN activations, ...). With glibc's default
// policy such blocks are mmap'ed and unmapped or trimmed back to the OS when freed, so every step
// page-faults all of them in again; measured on a TransformerEncoderLayer(256, 8, 1024) step at
// B = 8 that costs ~2.5x in CPU time (kernel page-fault time plus zeroing fresh pages).
// keep_freed_memory_for_reuse() serves every block from the heap (M_MMAP_MAX = 0) and never
// trims it (M_TRIM_THRESHOLD = -1), so the next step reuses the same warm pages. Both settings
// are needed (measured: either alone gains little). The cost: the process keeps its peak heap. Call it once at the start of main (launch/, benchmarks).
#pragma once

namespace up {

// Returns false when the C library rejected the settings (non-glibc: then it is a no-op).
bool keep_freed_memory_for_reuse();

}  // namespace up
