// libFuzzer target: arbitrary bytes as a shard; every record is read and checked. Any
// std::exception is a clean rejection; a crash, hang or sanitizer report is a bug.
#include "storage/shard.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> aligned(data, data + size);  // the reader expects float-aligned storage
  try {
    const up::storage::ShardReader reader(aligned, "fuzz.shard");
    for (int64_t i = 0; i < reader.size() && i < 64; ++i) {
      try {
        reader.validate_record(i);
        if (reader.kind() == up::storage::ShardKind::kPair) (void)up::storage::record_to_pair(reader.record(i));
      } catch (const std::exception&) {
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
