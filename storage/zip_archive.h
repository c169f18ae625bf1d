// A zip container as Python's zipfile writes it for np.savez / np.savez_compressed: members
// stored (method 0) or deflated (method 8), with or without zip64 records. Decompression and
// CRC-32 come from zlib; this file only walks the container's headers.
//
// Reading checks every offset against the buffer, the sizes, and each member's CRC-32, and
// throws std::runtime_error "<where>: <member>: <reason>". Writing produces deterministic bytes
// (fixed 1980-01-01 timestamps), without zip64, so it refuses members of 4 GiB or more.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace up::storage {

struct ZipMember {
  std::string name;
  std::vector<uint8_t> data;  // uncompressed bytes
};

enum class ZipCompression { kStored, kDeflated };

std::vector<ZipMember> parse_zip(std::span<const uint8_t> bytes, std::string_view where);
std::vector<uint8_t> serialize_zip(const std::vector<ZipMember>& members, ZipCompression compression);

}  // namespace up::storage
