// The pair shard's block checksums: a flipped data byte is caught on the first read of its block
// (naming file, records and block), and mark_all_blocks_verified() — for callers whose other
// processes checked the file already (the distributed dictionary build) — skips the check;
// validate_record names the bad value's record, field and element.
#include "storage/shard.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <vector>

namespace up::storage {
namespace {

std::filesystem::path corrupt_shard(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "pairs.shard";
  ShardWriter writer(path, ShardKind::kPair, /*records_per_block=*/4);
  for (int i = 0; i < 10; ++i) {
    TrajectoryPair pair;
    pair.history[0] = static_cast<float>(i);
    writer.append(pair);
  }
  writer.finish();
  // The data ends where the 3 block CRCs begin; record 5 (block 1) gets one byte flipped.
  const auto at = static_cast<std::streamoff>(std::filesystem::file_size(path) - 3 * 4 - 5 * 341 * 4);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekg(at);
  const char byte = static_cast<char>(file.get() ^ 0x40);
  file.seekp(at);
  file.put(byte);
  return path;
}

TEST(ShardChecksum, FlippedByteIsCaughtInItsBlockOnly) {
  const ShardReader reader(corrupt_shard(testing::scratch_dir()));
  EXPECT_EQ(reader.record(3)[0], 3.0f);  // block 0 is intact
  try {
    reader.record(5);
    FAIL() << "corrupt block accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pairs.shard: record 4..7 (block 1): checksum mismatch"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(reader.record(9)[0], 9.0f);  // block 2 is intact
}

TEST(ShardChecksum, MarkedBlocksAreNotCheckedAgain) {
  const ShardReader reader(corrupt_shard(testing::scratch_dir()));
  reader.mark_all_blocks_verified();
  EXPECT_NO_THROW(reader.record(5));
}

// validate_record names the record, the field and the element of a non-finite value (found after
// the vectorised all-finite scan says there is one), and a source that is not a PairSource code.
TEST(ShardChecksum, ValidateRecordNamesTheBadValue) {
  const std::filesystem::path path = testing::scratch_dir() / "bad_values.shard";
  {
    ShardWriter writer(path, ShardKind::kPair, /*records_per_block=*/4);
    std::vector<float> record(341, 0.0f);
    writer.append(std::span<const float>(record));  // record 0: fine
    record[117] = std::numeric_limits<float>::quiet_NaN();
    writer.append(std::span<const float>(record));  // record 1: future element 17 is NaN
    record[117] = 0.0f;
    record[340] = 7.0f;
    writer.append(std::span<const float>(record));  // record 2: source 7
    record[340] = 0.0f;
    record[3] = -std::numeric_limits<float>::infinity();
    writer.append(std::span<const float>(record));  // record 3: history element 3 is -inf
    writer.finish();
  }
  const ShardReader reader(path);
  EXPECT_NO_THROW(reader.validate_record(0));
  auto message = [&](int64_t index) {
    try {
      reader.validate_record(index);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(1).find("bad_values.shard: record 1: future non-finite at element 117"), std::string::npos)
      << message(1);
  EXPECT_NE(message(2).find("bad_values.shard: record 2: source 7.000000 is not a source code"), std::string::npos)
      << message(2);
  EXPECT_NE(message(3).find("bad_values.shard: record 3: history non-finite at element 3"), std::string::npos)
      << message(3);
}

}  // namespace
}  // namespace up::storage
