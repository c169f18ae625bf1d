// Little-endian integers in byte buffers: the byte order of every uniplanner file format.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace up::storage {

// Writes the low `bytes` bytes of `value` to out[0..bytes), least significant first.
inline void put_le(void* out, uint64_t value, int bytes) {
  auto* p = static_cast<unsigned char*>(out);
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<unsigned char>((value >> (8 * i)) & 0xff);
}

// Appends the low `bytes` bytes of `value`, least significant first.
inline void append_le(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

// Reads `bytes` bytes at `in` as an unsigned little-endian integer.
inline uint64_t get_le(const void* in, int bytes) {
  const auto* p = static_cast<const unsigned char*>(in);
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<uint64_t>(p[i]) << (8 * i);
  return value;
}

}  // namespace up::storage
