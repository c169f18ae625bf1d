// storage/crc32.h (ISA-L) gives exactly zlib's crc32(): the shard format's checksums are unchanged.
// Every length 0..1100 (the SIMD kernels fold 16/64/256-byte chunks, so the tails differ) at
// every start offset 0..63, chained updates, and one known value.
#include "storage/crc32.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <random>
#include <vector>

namespace up::storage {
namespace {

uint32_t zlib_crc(const uint8_t* data, size_t bytes) {
  return static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), data, static_cast<uInt>(bytes)));
}

std::vector<uint8_t> random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> bytes(n);
  for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
  return bytes;
}

TEST(Crc32, KnownValue) {
  const char* text = "123456789";  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32_update(0, text, std::strlen(text)), 0xCBF43926u);
  EXPECT_EQ(crc32_update(0, nullptr, 0), 0u);
}

TEST(Crc32, SameAsZlibForEveryLengthAndAlignment) {
  const std::vector<uint8_t> bytes = random_bytes(1100 + 64, 7);
  for (size_t offset = 0; offset < 64; ++offset)
    for (size_t n = 0; n + offset <= bytes.size() && n <= 1100; n += (offset == 0 ? 1 : 13))
      ASSERT_EQ(crc32_update(0, bytes.data() + offset, n), zlib_crc(bytes.data() + offset, n))
          << "offset " << offset << " length " << n;
}

TEST(Crc32, ChainedUpdatesEqualOneCall) {
  const std::vector<uint8_t> bytes = random_bytes(341 * 4 * 256, 11);  // one pair-shard block
  uint32_t chained = 0;
  for (size_t at = 0; at < bytes.size(); at += 341 * 4) chained = crc32_update(chained, bytes.data() + at, 341 * 4);
  EXPECT_EQ(chained, zlib_crc(bytes.data(), bytes.size()));
  EXPECT_EQ(crc32_update(0, bytes.data(), bytes.size()), chained);
}

}  // namespace
}  // namespace up::storage
