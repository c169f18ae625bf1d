// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320): the checksum zlib's crc32() and gzip
// compute, here by Intel ISA-L's crc32_gzip_refl (PCLMULQDQ / AVX-512 folding chosen at run time,
// several times zlib's table-driven speed). Same values as zlib, so the shard format is unchanged.
//
//   crc32_update(0, a ++ b) == crc32_update(crc32_update(0, a), b)   (start a new CRC from 0)
#pragma once

#include <cstddef>
#include <cstdint>

namespace up::storage {

uint32_t crc32_update(uint32_t crc, const void* data, size_t bytes);

}  // namespace up::storage
