#include "storage/importers/tfrecord_writer.h"

#include "storage/importers/crc32c.h"

namespace up::storage {
namespace {

void append_le(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}

}  // namespace

std::string frame_tfrecord(std::span<const uint8_t> data) {
  std::string out;
  append_le(out, data.size(), 8);
  append_le(out, masked_crc32c(std::span(reinterpret_cast<const uint8_t*>(out.data()), 8)), 4);
  out.append(reinterpret_cast<const char*>(data.data()), data.size());
  append_le(out, masked_crc32c(data), 4);
  return out;
}

}  // namespace up::storage
