// CRC-32C (Castagnoli) and TFRecord's checksum mask (ref/datasets.md §2.1). The CRC is Intel ISA-L's
// crc32_iscsi (SSE4.2 crc32 instructions / folding chosen at run time; zlib's crc32 is the other
// polynomial), the library that also computes the shards' CRC-32 (storage/crc32.h).
//   crc32c: reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF;
//           crc32c("123456789") = 0xE3069283.
//   mask:   rotr32(crc, 15) + 0xA282EAD8 (mod 2^32).
#pragma once

#include <cstdint>
#include <span>

namespace up::storage {

uint32_t crc32c(std::span<const uint8_t> bytes);
uint32_t masked_crc32c(std::span<const uint8_t> bytes);

}  // namespace up::storage
