// The pair shard's block checksums: a flipped data byte is caught on the first read of its block
// (naming file, records and block), and mark_all_blocks_verified() — for callers whose other
// processes checked the file already (the distributed dictionary build) — skips the check.
#include "storage/shard.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <fstream>

namespace up {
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
    EXPECT_NE(std::string(e.what()).find("pairs.shard: record 4..7 (block 1): checksum mismatch"), std::string::npos) << e.what();
  }
  EXPECT_EQ(reader.record(9)[0], 9.0f);  // block 2 is intact
}

TEST(ShardChecksum, MarkedBlocksAreNotCheckedAgain) {
  const ShardReader reader(corrupt_shard(testing::scratch_dir()));
  reader.mark_all_blocks_verified();
  EXPECT_NO_THROW(reader.record(5));
}

}  // namespace
}  // namespace up
