#include "storage/importers/blosc_chunk.h"

#include <blosc.h>

#include <stdexcept>

namespace up::storage {

std::vector<uint8_t> decompress_blosc_chunk(std::span<const uint8_t> chunk, size_t expected_bytes,
                                            size_t expected_typesize, const std::string& where) {
  auto fail = [&](const std::string& reason) -> std::runtime_error {
    return std::runtime_error(where + ": blosc chunk: " + reason);
  };
  if (chunk.size() < BLOSC_MIN_HEADER_LENGTH)
    throw fail("truncated header (" + std::to_string(chunk.size()) + " of 16 bytes)");
  size_t nbytes = 0, cbytes = 0, blocksize = 0, typesize = 0;
  int flags = 0;
  blosc_cbuffer_sizes(chunk.data(), &nbytes, &cbytes, &blocksize);
  blosc_cbuffer_metainfo(chunk.data(), &typesize, &flags);
  if (cbytes != chunk.size())
    throw fail("header says " + std::to_string(cbytes) + " compressed bytes, the file has " +
               std::to_string(chunk.size()));
  if (nbytes != expected_bytes)
    throw fail("uncompressed size " + std::to_string(nbytes) + " (expected " + std::to_string(expected_bytes) + ")");
  if (typesize != expected_typesize % 256)  // the header byte holds typesize mod 256
    throw fail("typesize " + std::to_string(typesize) + " (expected the record size " +
               std::to_string(expected_typesize) + ")");
  if (blosc_cbuffer_validate(chunk.data(), chunk.size(), &nbytes) != 0) throw fail("invalid header");
  std::vector<uint8_t> out(expected_bytes);
  const int written = blosc_decompress_ctx(chunk.data(), out.data(), out.size(), 1);
  if (written < 0 || static_cast<size_t>(written) != expected_bytes)
    throw fail("corrupt data (blosc returned " + std::to_string(written) + ")");
  return out;
}

}  // namespace up::storage
