// DataParallel (dist/data_parallel.h) end to end on a small Linear model, under 2 ranks:
// equivalence with one process on the global batch, agreed skips, divergence detection.
#include "dist/data_parallel.h"

#include "tests/common/small_model.h"
#include "tests/common/test_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace up::dist {
namespace {

using namespace up::testing;

constexpr int64_t kRowsPerRank = 4;
constexpr float kLearningRate = 0.2f;
constexpr uint64_t kInitSeed = 7;

struct Replica {
  ParameterStore store;
  SmallModel model;
  DataParallel dp;
  Replica(const Communicator& world, uint64_t seed, DataParallelConfig config)
      : model(store, seed), dp(world, store, config) {}
};

DataParallelConfig many_buckets() {
  DataParallelConfig config;
  config.sync.bucket_bytes = 64;  // one or two parameters per bucket
  config.checksum_every_steps = 5;
  config.step_timeout_seconds = 60.0;
  return config;
}

// One data-parallel step on this rank's rows of the global batch; returns the outcome.
StepOutcome data_parallel_step(Replica& replica, const Communicator& world, int64_t step,
                               float poison_loss_on_rank1 = 0.0f) {
  const Batch global = batch_for(step, kRowsPerRank * world.size());
  replica.dp.begin_step(step);
  float loss = replica.model.forward_backward(rows_of(global, world.rank() * kRowsPerRank, kRowsPerRank));
  if (world.rank() == 1) loss += poison_loss_on_rank1;
  StepOutcome outcome = replica.dp.finish_gradients(loss);
  if (outcome.apply) sgd_step(replica.store, kLearningRate);
  replica.dp.end_step();
  return outcome;
}

double max_abs(std::span<const float> values) {
  double m = 0.0;
  for (float v : values) m = std::max(m, static_cast<double>(std::fabs(v)));
  return m;
}

void expect_two_ranks_equal_one_process(ReductionEngine engine) {
  const Communicator& world = test_world();
  DataParallelConfig config = many_buckets();
  config.sync.engine = engine;
  // Rank 1 starts from different weights: broadcast_parameters must replace them with rank 0's.
  Replica replica(world, world.rank() == 0 ? kInitSeed : kInitSeed + 99, config);
  replica.dp.broadcast_parameters();

  ParameterStore reference_store;  // one process, the whole global batch, no communication
  SmallModel reference(reference_store, kInitSeed);
  ASSERT_TRUE(
      std::equal(reference_store.values().begin(), reference_store.values().end(), replica.store.values().begin()));

  for (int64_t step = 0; step < 20; ++step) {
    const StepOutcome outcome = data_parallel_step(replica, world, step);
    ASSERT_TRUE(outcome.apply) << outcome.reason;
    reference_store.zero_grad();
    reference.forward_backward(batch_for(step, kRowsPerRank * world.size()));
    sgd_step(reference_store, kLearningRate);
  }
  double max_diff = 0.0;
  for (size_t i = 0; i < reference_store.values().size(); ++i)
    max_diff =
        std::max(max_diff, static_cast<double>(std::fabs(reference_store.values()[i] - replica.store.values()[i])));
  const double relative = max_diff / max_abs(reference_store.values());
  std::printf("rank %d: 20 steps, max relative parameter difference vs 1 process %.3g\n", world.rank(), relative);
  EXPECT_LE(relative, 1e-5);
  // The parameters moved (the comparison is not between two untouched initialisations).
  ParameterStore initial;
  SmallModel untouched(initial, kInitSeed);
  double moved = 0.0;
  for (size_t i = 0; i < initial.values().size(); ++i)
    moved = std::max(moved, static_cast<double>(std::fabs(initial.values()[i] - replica.store.values()[i])));
  EXPECT_GT(moved, 1e-2);
  EXPECT_NO_THROW(replica.dp.check_parameters());
}

TEST(DataParallel, TwoRanksEqualOneProcessOnTheGlobalBatchAfter20Steps) {
  expect_two_ranks_equal_one_process(ReductionEngine::kReductionThread);
}

TEST(DataParallel, TwoRanksEqualOneProcessWithTheNonblockingEngine) {
  expect_two_ranks_equal_one_process(ReductionEngine::kNonblocking);
}

TEST(DataParallel, DeliberateDivergenceIsDetectedOnEveryRank) {
  const Communicator& world = test_world();
  Replica replica(world, kInitSeed, many_buckets());
  replica.dp.broadcast_parameters();
  for (int64_t step = 0; step < 3; ++step) data_parallel_step(replica, world, step);
  EXPECT_NO_THROW(replica.dp.check_parameters());
  if (world.rank() == 1) {  // one bit of one weight
    float& w = replica.store.find("net.second.weight").value()[5];
    w = std::nextafter(w, 1.0f);
  }
  try {
    replica.dp.check_parameters();
    ADD_FAILURE() << "rank " << world.rank() << ": divergence not detected";
  } catch (const RanksDivergedError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("rank(s) 1 differ from rank 0"), std::string::npos) << message;
    EXPECT_NE(message.find("'net.second.weight'"), std::string::npos) << message;
  }
}

TEST(DataParallel, PeriodicChecksumStopsTrainingWhenRanksDiverge) {
  const Communicator& world = test_world();
  Replica replica(world, kInitSeed, many_buckets());  // checksum every 5 steps
  replica.dp.broadcast_parameters();
  if (world.rank() == 0) replica.store.find("net.head.bias").value()[0] += 1e-3f;
  int64_t stopped_at = -1;
  for (int64_t step = 0; step < 10 && stopped_at < 0; ++step) {
    try {
      data_parallel_step(replica, world, step);
    } catch (const RanksDivergedError&) {
      stopped_at = step;
    }
  }
  EXPECT_EQ(stopped_at, 4);  // the first checksum step
}

TEST(DataParallel, NanLossOnOneRankSkipsTheStepOnBoth) {
  const Communicator& world = test_world();
  Replica replica(world, kInitSeed, many_buckets());
  replica.dp.broadcast_parameters();
  data_parallel_step(replica, world, 0);
  const std::vector<float> before(replica.store.values().begin(), replica.store.values().end());
  const StepOutcome outcome = data_parallel_step(replica, world, 1, std::nanf(""));
  EXPECT_FALSE(outcome.apply);
  EXPECT_NE(outcome.reason.find("non-finite loss on rank(s) 1"), std::string::npos) << outcome.reason;
  EXPECT_TRUE(std::equal(before.begin(), before.end(), replica.store.values().begin()));
  EXPECT_EQ(replica.dp.skipped_steps(), 1);
  const StepOutcome next = data_parallel_step(replica, world, 2);  // training goes on, in step
  EXPECT_TRUE(next.apply);
  EXPECT_NO_THROW(replica.dp.check_parameters());
}

TEST(DataParallel, NanGradientOnOneRankStopsBothUnderStopPolicy) {
  const Communicator& world = test_world();
  DataParallelConfig config = many_buckets();
  config.on_non_finite = NonFinitePolicy::kStop;
  Replica replica(world, kInitSeed, config);
  replica.dp.broadcast_parameters();
  replica.dp.begin_step(0);
  const Batch global = batch_for(0, kRowsPerRank * world.size());
  Batch mine = rows_of(global, world.rank() * kRowsPerRank, kRowsPerRank);
  if (world.rank() == 0) mine.x[3] = std::numeric_limits<float>::infinity();
  const float loss = replica.model.forward_backward(mine);
  try {
    replica.dp.finish_gradients(world.rank() == 0 ? 1.0f : loss);  // rank 0 hides its bad loss
    ADD_FAILURE() << "rank " << world.rank() << ": the non-finite gradient was not agreed";
  } catch (const NonFiniteStepError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite gradient on rank(s) 0;"), std::string::npos) << e.what();
  }
  replica.dp.end_step();
}

TEST(DataParallel, MetricMeanIsWeightedBySampleCounts) {
  const Communicator& world = test_world();
  ParameterStore store;
  DataParallel dp(world, store);
  // rank r contributes r + 1 samples of value r: mean = sum r(r+1) / sum (r+1).
  const double r = world.rank();
  double numerator = 0.0, denominator = 0.0;
  for (int k = 0; k < world.size(); ++k) {
    numerator += k * (k + 1.0);
    denominator += k + 1.0;
  }
  EXPECT_DOUBLE_EQ(dp.mean_over_ranks(r * (r + 1.0), r + 1.0), numerator / denominator);
}

}  // namespace
}  // namespace up::dist
