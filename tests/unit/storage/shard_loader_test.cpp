// Shards and the loader: exact round trip, rank subsets that partition the data, seed+epoch
// shuffling, prefetching to the end, and bad records skipped and counted (or reported).
#include "storage/shard_loader.h"

#include "core/world/synthetic_dataset.h"
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

namespace up::storage {
namespace {

std::vector<TrajectoryPair> numbered_pairs(int n) {
  std::vector<TrajectoryPair> pairs(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    pairs[static_cast<size_t>(i)].history[0] = static_cast<float>(i);  // record id lives in history[0]
    pairs[static_cast<size_t>(i)].future[5] = 0.5f * static_cast<float>(i);
    pairs[static_cast<size_t>(i)].source = i % 2 ? PairSource::kWaymo : PairSource::kLyft;
  }
  return pairs;
}

std::filesystem::path write_pair_shard(const std::filesystem::path& path, const std::vector<TrajectoryPair>& pairs,
                                       uint32_t block = 8) {
  ShardWriter writer(path, ShardKind::kPair, block);
  for (const TrajectoryPair& p : pairs) writer.append(p);
  writer.finish();
  return path;
}

std::vector<int64_t> epoch_ids(ShardLoader& loader, int epoch, int64_t first_batch = 0) {
  std::vector<int64_t> ids;
  loader.start_epoch(epoch, first_batch);
  RecordBatch batch;
  while (loader.next(batch)) {
    const PairBatch pairs = pair_batch_from_records(batch);
    for (int64_t i = 0; i < pairs.size(); ++i) {
      EXPECT_EQ(static_cast<int64_t>(pairs.history.at({i, 0, 0})), batch.indices[static_cast<size_t>(i)]);
      ids.push_back(batch.indices[static_cast<size_t>(i)]);
    }
  }
  return ids;
}

TEST(Shard, SceneAndPairRecordsRoundTripExactly) {
  const auto dir = testing::scratch_dir();
  const Scene scene = world::generate_scene(world::DatasetStyle::kNuplan, 2, 0);
  {
    ShardWriter writer(dir / "s.shard", ShardKind::kScene);
    writer.append(scene);
    writer.append(scene);
    writer.finish();
  }
  const ShardReader reader(dir / "s.shard");
  ASSERT_EQ(reader.size(), 2);
  SceneBatch batch = SceneBatch::zeros(1);
  record_to_scene_batch(reader.record(1), 0, batch);
  const Scene back = scene_from_batch(batch, 0);
  for (const SceneTensorField& f : scene_tensor_fields())
    EXPECT_EQ((back.*f.in_scene).values(), (scene.*f.in_scene).values()) << f.key;

  const auto pairs = numbered_pairs(21);
  const ShardReader pair_reader(write_pair_shard(dir / "p.shard", pairs));
  EXPECT_EQ(record_to_pair(pair_reader.record(20)).history, pairs[20].history);
  EXPECT_EQ(record_to_pair(pair_reader.record(20)).source, PairSource::kLyft);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(pair_reader.record(0).data()) % 64, 0u) << "mapped records are aligned";
}

TEST(ShardLoader, RanksPartitionTheDataAndEpochsReshuffle) {
  const auto dir = testing::scratch_dir();
  const auto pairs = numbered_pairs(103);
  const std::vector<std::filesystem::path> shards = {
      write_pair_shard(dir / "a.shard", {pairs.begin(), pairs.begin() + 50}),
      write_pair_shard(dir / "b.shard", {pairs.begin() + 50, pairs.end()})};
  std::set<int64_t> seen;
  for (int rank = 0; rank < 3; ++rank) {
    LoaderConfig c;
    c.batch_size = 5;
    c.seed = 9;
    c.rank = rank;
    c.world_size = 3;
    c.drop_last = false;
    ShardLoader loader(shards, c);
    EXPECT_EQ(loader.rank_records(), 34);  // 103 / 3, the remainder is dropped so ranks stay in step
    const auto ids = epoch_ids(loader, 0);
    EXPECT_EQ(ids.size(), 34u);
    for (int64_t id : ids) EXPECT_TRUE(seen.insert(id).second) << "record " << id << " on two ranks";
    EXPECT_EQ(epoch_ids(loader, 0), ids) << "same seed and epoch, same order";
    EXPECT_NE(epoch_ids(loader, 1), ids) << "another epoch, another order";
  }
  EXPECT_EQ(seen.size(), 102u);
}

TEST(ShardLoader, DropLastKeepsFullBatches) {
  const auto dir = testing::scratch_dir();
  LoaderConfig c;
  c.batch_size = 4;
  c.prefetch_batches = 1;
  ShardLoader loader({write_pair_shard(dir / "a.shard", numbered_pairs(10))}, c);
  EXPECT_EQ(epoch_ids(loader, 0).size(), 8u);
  loader.start_epoch(1);  // abandoning an epoch midway stops the producer cleanly
  RecordBatch batch;
  ASSERT_TRUE(loader.next(batch));
  loader.start_epoch(2);
  EXPECT_EQ(epoch_ids(loader, 3).size(), 8u);
}

// A resume mid-epoch starts at its batch without reading the ones before: the same records follow.
TEST(ShardLoader, AnEpochStartedAtABatchContinuesTheSameOrder) {
  const auto dir = testing::scratch_dir();
  LoaderConfig c;
  c.batch_size = 4;
  c.seed = 5;
  c.rank = 1;
  c.world_size = 2;
  ShardLoader loader({write_pair_shard(dir / "a.shard", numbered_pairs(37))}, c);
  const std::vector<int64_t> whole = epoch_ids(loader, 2);
  ASSERT_EQ(whole.size(), 16u);  // 18 records on this rank, 4 full batches
  EXPECT_EQ(epoch_ids(loader, 2, 3), std::vector<int64_t>(whole.begin() + 12, whole.end()));
  EXPECT_TRUE(epoch_ids(loader, 2, 4).empty());
  c.skip_bad_records = true;
  ShardLoader skipping({dir / "a.shard"}, c);
  EXPECT_THROW(skipping.start_epoch(2, 1), std::invalid_argument);
}

TEST(ShardLoader, BadRecordsAreReportedOrSkippedAndCounted) {
  const auto dir = testing::scratch_dir();
  auto pairs = numbered_pairs(32);
  const auto path = write_pair_shard(dir / "a.shard", pairs, 8);
  // Corrupt one float of record 9 (block 1) in place: its block checksum no longer matches.
  std::vector<uint8_t> bytes = read_file_bytes(path);
  const ShardReader probe(bytes, "probe");
  const size_t offset = static_cast<size_t>(reinterpret_cast<const uint8_t*>(probe.record(9).data()) - bytes.data());
  const float nan = std::nanf("");
  std::memcpy(bytes.data() + offset + 4, &nan, sizeof nan);
  write_file_atomically(path, bytes);

  LoaderConfig c;
  c.batch_size = 4;
  c.shuffle = false;
  {
    ShardLoader strict({path}, c);
    strict.start_epoch(0);
    RecordBatch batch;
    try {
      while (strict.next(batch)) {
      }
      FAIL() << "corruption not reported";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("a.shard: record 8..15 (block 1): checksum mismatch"), std::string::npos)
          << e.what();
    }
  }
  c.skip_bad_records = true;
  ShardLoader lenient({path}, c);
  EXPECT_EQ(epoch_ids(lenient, 0).size(), 24u);  // the 8 records of the bad block are skipped
  EXPECT_EQ(lenient.bad_records(), 8);
}

}  // namespace
}  // namespace up::storage
