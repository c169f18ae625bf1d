// The coordinator under 2 ranks on the toy pipeline (tests/common/toy_pipeline.h): both ranks
// agree on the run, a stop requested on ONE rank (as a signal to one process would) makes both
// checkpoint and exit, and the resumed run is bit-identical to the uninterrupted 2-rank run.
#include "phases/coordinator.h"
#include "phases/stop_signal.h"
#include "storage/checkpoint.h"
#include "tests/common/test_world.h"
#include "tests/common/toy_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace up::phases {
namespace {

RunConfig toy_config(const std::string& name) {
  const dist::Communicator& world = testing::test_world();
  RunConfig config;
  config.run_dir = "/tmp/uniplanner_coordinator_ranks_test_" + name;
  if (world.is_root()) std::filesystem::remove_all(config.run_dir);
  world.barrier();
  for (PhaseSchedule* schedule : {&config.gftm, &config.main, &config.hftdn}) {
    schedule->epochs = 2;
    schedule->batch_size = 8;
    schedule->lr = 1e-2;
  }
  config.checkpoint.every_steps = 3;
  return config;
}

std::string final_params(const RunConfig& config) {
  return storage::parameters_sha256(storage::read_checkpoint(config.run_dir + "/final.ckpt").parameters);
}

TEST(CoordinatorRanks, AStopOnOneRankStopsBothAndTheResumeIsBitIdentical) {
  const dist::Communicator& world = testing::test_world();
  ASSERT_EQ(world.size(), 2);
  const RunConfig reference = toy_config("reference");
  testing::ToyPipeline uninterrupted({});
  ASSERT_TRUE(run_pipeline(reference, uninterrupted, world).finished);
  const std::string expected = final_params(reference);
  EXPECT_EQ(storage::read_checkpoint(reference.run_dir + "/final.ckpt").world_size, 2);

  const RunConfig config = toy_config("stopped");
  int stops = 0;
  for (int64_t stop_at : {4, 9, 2, 7}) {
    clear_stop_request();
    testing::ToyPipeline pipeline({.stop_after_calls = world.rank() == 1 ? stop_at : -1});
    if (!run_pipeline(config, pipeline, world).finished) ++stops;
  }
  clear_stop_request();
  testing::ToyPipeline last({});
  ASSERT_TRUE(run_pipeline(config, last, world).finished);
  EXPECT_EQ(stops, 4);
  EXPECT_EQ(final_params(config), expected);
}

// The same global batch (8) split over 2 ranks through dist::DataParallel, against one process
// alone (a world of one beside the 2-rank world): the final parameters agree to a relative 1e-5.
TEST(CoordinatorRanks, TwoRanksTrainLikeOneProcessOnTheSameGlobalBatch) {
  const dist::Communicator& world = testing::test_world();
  const RunConfig two_ranks = toy_config("two_ranks");
  testing::ToyPipeline pipeline({});
  ASSERT_TRUE(run_pipeline(two_ranks, pipeline, world).finished);
  if (!world.is_root()) return;
  const dist::Communicator alone(dist::Communicator::Mode::kSingleProcess);
  RunConfig one_process = two_ranks;
  one_process.run_dir = "/tmp/uniplanner_coordinator_ranks_test_one_process";
  std::filesystem::remove_all(one_process.run_dir);
  testing::ToyPipeline single({});
  ASSERT_TRUE(run_pipeline(one_process, single, alone).finished);
  const auto expected = storage::read_checkpoint(one_process.run_dir + "/final.ckpt").parameters;
  const auto actual = storage::read_checkpoint(two_ranks.run_dir + "/final.ckpt").parameters;
  ASSERT_EQ(actual.size(), expected.size());
  double max_relative = 0.0;
  for (size_t t = 0; t < expected.size(); ++t)
    for (size_t i = 0; i < expected[t].values.size(); ++i) {
      const double scale = std::max(1e-3, std::abs(static_cast<double>(expected[t].values[i])));
      max_relative = std::max(max_relative, std::abs(actual[t].values[i] - expected[t].values[i]) / scale);
    }
  EXPECT_LE(max_relative, 1e-5);
}

TEST(CoordinatorRanks, ACheckpointFromAnotherWorldSizeIsRefused) {
  const dist::Communicator& world = testing::test_world();
  const RunConfig config = toy_config("world_size");
  clear_stop_request();
  testing::ToyPipeline stopping({.stop_after_calls = 5});
  ASSERT_FALSE(run_pipeline(config, stopping, world).finished);
  clear_stop_request();
  if (world.is_root()) {  // pretend the run was written by 3 ranks
    for (const std::string& path : RunDirectory(config.run_dir).step_checkpoints(Phase::kGftm)) {
      storage::CheckpointState state = storage::read_checkpoint(path);
      state.world_size = 3;
      storage::write_checkpoint(path, state);
    }
  }
  world.barrier();
  testing::ToyPipeline pipeline({});
  try {
    run_pipeline(config, pipeline, world);
    FAIL() << "a 3-rank checkpoint was resumed by 2 ranks";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("written by 3 ranks, this run has 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up::phases
