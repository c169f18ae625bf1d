// Held-out examples read chunk by chunk: a shard and the .npz files it was packed from give the
// same records for the same indices, in the order asked; a damaged shard record is a clear error
// naming the file and the record, found when its chunk is read.
#include "phases/heldout_examples.h"

#include "core/world/synthetic_dataset.h"
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/scene_npz.h"
#include "tests/common/real_datasets.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

namespace up::phases {
namespace {

namespace fs = std::filesystem;

// Three synthetic scenes as .npz files and as one shard of the same order.
struct HeldoutFixture {
  std::vector<fs::path> files;
  fs::path shard;
};

HeldoutFixture write_heldout(const fs::path& dir) {
  HeldoutFixture fixture{{}, dir / "scenes-heldout.shard"};
  storage::ShardWriter writer(fixture.shard, storage::ShardKind::kScene, /*records_per_block=*/1);
  for (uint64_t i = 0; i < 3; ++i) {
    const Scene scene = world::generate_scene(world::DatasetStyle::kNuplan, 7, i);
    fixture.files.push_back(dir / ("scene_" + std::to_string(i) + ".npz"));
    storage::write_scene_npz(fixture.files.back(), scene);
    writer.append(scene);
  }
  writer.finish();
  return fixture;
}

TEST(HeldoutExamples, ShardAndNpzFilesGiveTheSameRecordsInTheOrderAsked) {
  const HeldoutFixture fixture = write_heldout(testing::scratch_dir());
  const HeldoutExamples from_shard = HeldoutExamples::from_shard(fixture.shard);
  const HeldoutExamples from_files = HeldoutExamples::from_scene_files(fixture.files);
  ASSERT_EQ(from_shard.size(), 3);
  ASSERT_EQ(from_files.size(), 3);
  const std::vector<int64_t> chunk = {2, 0};
  const storage::RecordBatch a = from_shard.records(chunk);
  const storage::RecordBatch b = from_files.records(chunk);
  ASSERT_EQ(a.records.shape(), (Shape{2, storage::shard_record_floats(storage::ShardKind::kScene)}));
  ASSERT_EQ(a.records.shape(), b.records.shape());
  EXPECT_EQ(a.indices, chunk);
  EXPECT_EQ(std::memcmp(a.records.data(), b.records.data(), static_cast<size_t>(a.records.numel()) * sizeof(float)), 0);

  // Row 0 is scene 2, row 1 scene 0: the records differ, and each is its own scene's.
  const storage::RecordBatch only_zero = from_shard.records(std::vector<int64_t>{0});
  const int64_t floats = a.records.dim(1);
  EXPECT_EQ(
      std::memcmp(a.records.data() + floats, only_zero.records.data(), static_cast<size_t>(floats) * sizeof(float)), 0);
  EXPECT_NE(std::memcmp(a.records.data(), only_zero.records.data(), static_cast<size_t>(floats) * sizeof(float)), 0);
}

TEST(HeldoutExamples, ADamagedShardRecordNamesTheFileAndTheRecordWhenItsChunkIsRead) {
  const HeldoutFixture fixture = write_heldout(testing::scratch_dir());
  std::vector<uint8_t> bytes = storage::read_file_bytes(fixture.shard);
  const size_t record_bytes =
      static_cast<size_t>(storage::shard_record_floats(storage::ShardKind::kScene)) * sizeof(float);
  // Where the records start: the intact record 1, found in the file (the header gives it too).
  const storage::RecordBatch intact = HeldoutExamples::from_shard(fixture.shard).records(std::vector<int64_t>{1});
  const auto* first = reinterpret_cast<const uint8_t*>(intact.records.data());
  const auto found = std::search(bytes.begin(), bytes.end(), first, first + record_bytes);
  ASSERT_NE(found, bytes.end());
  found[40] ^= 0x20;  // a byte of record 1
  storage::write_file_atomically(fixture.shard, bytes);

  const HeldoutExamples examples = HeldoutExamples::from_shard(fixture.shard);
  EXPECT_NO_THROW(examples.records(std::vector<int64_t>{0, 2}));  // records 0 and 2 are intact
  testing::expect_error_naming([&] { examples.records(std::vector<int64_t>{1}); },
                               {fixture.shard.filename().string(), "record 1", "checksum mismatch"});
}

}  // namespace
}  // namespace up::phases
