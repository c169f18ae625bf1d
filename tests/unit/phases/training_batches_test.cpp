// The training data path of the phases: the run's training .npz files packed once into shards
// (phases/synthetic_data.h), and the batches a phase trains on streamed from them through the
// ShardLoader (phases/training_batches.h): every rank the same number of disjoint batches whose
// records are exactly the packed scenes, whose union is the one-process global batch, and a
// resume position that continues with the very
// batches the uninterrupted stream had.
#include "phases/training_batches.h"

#include "phases/synthetic_data.h"
#include "storage/shard.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace up::phases {
namespace {

namespace fs = std::filesystem;

RunConfig data_config(const std::string& name) {
  RunConfig config;
  config.seed = 3;
  config.data.dir = (fs::temp_directory_path() / ("uniplanner_training_batches_test_" + name)).string();
  fs::remove_all(config.data.dir);
  config.data.train_scenes = 12;
  config.data.heldout_scenes = 1;
  config.data.pairs = 40;
  config.data.heldout_pairs = 4;
  return config;
}

RunConfig prepared_data(const std::string& name) {
  const RunConfig config = data_config(name);
  prepare_synthetic_data(config);
  pack_data_shards(config);
  return config;
}

// A model that trains from the scene shard and records every batch it is given.
class RecordingModel : public PhaseModel {
 public:
  explicit RecordingModel(std::string shard) : shard_(std::move(shard)) {}
  ParameterStore& store() override { return store_; }
  int64_t heldout_size() const override { return 0; }
  std::vector<std::string> train_shards() const override { return {shard_}; }
  double train_records(const storage::RecordBatch& batch, uint64_t) override {
    batches.push_back(batch.indices);
    records.push_back(batch.records.values());
    return 0.0;
  }
  MetricSums evaluate(std::span<const int64_t>) override { return {}; }

  std::vector<std::vector<int64_t>> batches;  // (steps, local batch) global record indices
  std::vector<std::vector<float>> records;    // (steps, local batch x record floats)

 private:
  std::string shard_;
  ParameterStore store_;
};

// Draws epoch `epoch` from `position` on: the batches' record indices.
std::vector<std::vector<int64_t>> stream(RecordingModel& model, int64_t batch_size, int rank, int world, int64_t epoch,
                                         int64_t position = 0) {
  TrainingBatches batches(model, batch_size, 11, rank, world);
  model.batches.clear();
  model.records.clear();
  batches.start_epoch(epoch, position);
  for (int64_t step = position; step < batches.steps_per_epoch(); ++step) batches.train_next(0);
  return model.batches;
}

TEST(TrainingBatches, RanksGetEqualDisjointBatchesOfExactlyThePackedScenes) {
  const RunConfig config = prepared_data("ranks");
  const std::vector<Scene> scenes = read_scenes(config, "train");
  ASSERT_EQ(scenes.size(), 12u);
  std::set<int64_t> seen;
  for (int rank = 0; rank < 2; ++rank) {
    RecordingModel model(training_shard(config, storage::ShardKind::kScene));
    const auto batches = stream(model, 4, rank, 2, 0);
    ASSERT_EQ(batches.size(), 3u) << "12 scenes, 2 ranks, 2 per rank and step";
    const int64_t floats = storage::shard_record_floats(storage::ShardKind::kScene);
    std::vector<float> expected(static_cast<size_t>(floats));
    for (size_t step = 0; step < batches.size(); ++step) {
      ASSERT_EQ(batches[step].size(), 2u);
      for (size_t row = 0; row < 2; ++row) {
        const int64_t index = batches[step][row];
        EXPECT_TRUE(seen.insert(index).second) << "record " << index << " given twice";
        storage::scene_to_record(scenes[static_cast<size_t>(index)], expected);
        EXPECT_TRUE(std::equal(expected.begin(), expected.end(), model.records[step].begin() + row * floats))
            << "rank " << rank << " step " << step << ": record " << index << " differs from its .npz scene";
      }
    }
  }
  EXPECT_EQ(seen.size(), 12u);
}

// What makes 2 ranks equal one process on the same global batch: step k's two rank batches
// together are the one-process step k batch.
TEST(TrainingBatches, TwoRanksTogetherTrainOnTheOneProcessGlobalBatch) {
  const RunConfig config = prepared_data("global_batch");
  RecordingModel model(training_shard(config, storage::ShardKind::kScene));
  const auto one = stream(model, 4, 0, 1, 2);
  const auto rank0 = stream(model, 4, 0, 2, 2);
  const auto rank1 = stream(model, 4, 1, 2, 2);
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(rank0.size(), one.size());
  ASSERT_EQ(rank1.size(), one.size());
  for (size_t step = 0; step < one.size(); ++step) {
    std::vector<int64_t> both = rank0[step];
    both.insert(both.end(), rank1[step].begin(), rank1[step].end());
    std::vector<int64_t> global = one[step];
    std::sort(both.begin(), both.end());
    std::sort(global.begin(), global.end());
    EXPECT_EQ(both, global) << "step " << step;
  }
}

TEST(TrainingBatches, EpochsReshuffleAndAResumePositionContinuesTheSameBatches) {
  const RunConfig config = prepared_data("resume");
  RecordingModel model(training_shard(config, storage::ShardKind::kScene));
  const auto epoch1 = stream(model, 2, 0, 1, 1);
  const std::vector<std::vector<float>> records1 = model.records;
  ASSERT_EQ(epoch1.size(), 6u);
  EXPECT_NE(stream(model, 2, 0, 1, 0), epoch1);
  EXPECT_EQ(stream(model, 2, 0, 1, 1), epoch1) << "an epoch's batches are a function of (seed, epoch)";
  const auto resumed = stream(model, 2, 0, 1, 1, 4);
  EXPECT_EQ(resumed, std::vector<std::vector<int64_t>>(epoch1.begin() + 4, epoch1.end()));
  EXPECT_EQ(model.records, std::vector<std::vector<float>>(records1.begin() + 4, records1.end()));
}

TEST(TrainingBatches, PairShardHoldsThePairFilesInOrder) {
  const RunConfig config = prepared_data("pairs");
  const std::vector<TrajectoryPair> pairs = read_pairs(config, "train");
  const storage::ShardReader shard(training_shard(config, storage::ShardKind::kPair));
  ASSERT_EQ(shard.size(), static_cast<int64_t>(pairs.size()));
  std::vector<float> expected(static_cast<size_t>(shard.record_floats()));
  for (int64_t i = 0; i < shard.size(); ++i) {
    storage::pair_to_record(pairs[static_cast<size_t>(i)], expected);
    const std::span<const float> record = shard.record(i);
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), record.begin())) << "pair " << i;
  }
}

TEST(TrainingBatches, ShardsArePackedOnceAndRepackedWhenTheNpzFilesChange) {
  const RunConfig config = prepared_data("repack");
  const fs::path shard = training_shard(config, storage::ShardKind::kScene);
  const auto packed_at = fs::last_write_time(shard);
  pack_data_shards(config);
  EXPECT_EQ(fs::last_write_time(shard), packed_at) << "unchanged .npz files are not packed again";
  fs::path first;
  for (const auto& entry : fs::directory_iterator(fs::path(config.data.dir) / "scenes" / "train"))
    if (first.empty() || entry.path() < first) first = entry.path();
  fs::remove(first);
  pack_data_shards(config);
  EXPECT_EQ(storage::ShardReader(shard).size(), 11);
}

TEST(TrainingBatches, ErrorsNameTheDirectoryAndTheBatchSize) {
  const RunConfig config = data_config("errors");
  fs::create_directories(fs::path(config.data.dir) / "scenes" / "train");
  try {
    pack_data_shards(config);
    FAIL() << "packing an empty directory must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scenes/train: no .npz files"), std::string::npos) << e.what();
  }
  const RunConfig prepared = prepared_data("batch_size");
  RecordingModel model(training_shard(prepared, storage::ShardKind::kScene));
  EXPECT_THROW(TrainingBatches(model, 3, 0, 0, 2), std::invalid_argument);   // 3 over 2 ranks
  EXPECT_THROW(TrainingBatches(model, 14, 0, 0, 2), std::invalid_argument);  // more than 12 scenes
}

}  // namespace
}  // namespace up::phases
