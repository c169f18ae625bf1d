// Decompresses one blosc1 chunk (ref/datasets.md §3.4) with Debian's c-blosc, after checking its
// 16-byte header against what the caller expects: the compressed size on disk, the uncompressed
// size (records per chunk × record bytes) and the typesize (the record size in L5 zarrs).
// Errors name the chunk: "<zarr>/agents/1: blosc chunk: uncompressed size 100 (expected 2320000)".
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace up::storage {

std::vector<uint8_t> decompress_blosc_chunk(std::span<const uint8_t> chunk, size_t expected_bytes,
                                            size_t expected_typesize, const std::string& where);

}  // namespace up::storage
