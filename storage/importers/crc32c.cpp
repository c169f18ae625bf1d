#include "storage/importers/crc32c.h"

#include <isa-l/crc.h>

#include <algorithm>
#include <climits>

namespace up::storage {
namespace {

constexpr uint32_t kMaskDelta = 0xA282EAD8u;

}  // namespace

uint32_t crc32c(std::span<const uint8_t> bytes) {
  // ISA-L takes an int length and neither inverts the initial value nor the result itself.
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t done = 0; done < bytes.size();) {
    const size_t piece = std::min<size_t>(bytes.size() - done, INT_MAX);
    crc = crc32_iscsi(const_cast<uint8_t*>(bytes.data() + done), static_cast<int>(piece), crc);
    done += piece;
  }
  return crc ^ 0xFFFFFFFFu;
}

uint32_t masked_crc32c(std::span<const uint8_t> bytes) {
  const uint32_t crc = crc32c(bytes);
  return ((crc >> 15) | (crc << 17)) + kMaskDelta;
}

}  // namespace up::storage
