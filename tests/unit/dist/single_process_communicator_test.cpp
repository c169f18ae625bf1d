// Without mpirun the communicator is a world of one that never calls MPI: collectives are the
// identity and the training code needs no second path.
#include "dist/communicator.h"
#include "dist/data_parallel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace up::dist {
namespace {

TEST(SingleProcessCommunicator, IsAWorldOfOneWithIdentityCollectives) {
  ASSERT_FALSE(started_by_mpi_launcher()) << "this unit test must run without mpirun";
  Communicator world;
  EXPECT_FALSE(world.uses_mpi());
  EXPECT_EQ(world.rank(), 0);
  EXPECT_EQ(world.size(), 1);
  std::vector<float> data = {1.5f, -2.0f, 3.0f};
  world.allreduce(std::span<float>(data), ReduceOp::kSum);
  EXPECT_EQ(data, (std::vector<float>{1.5f, -2.0f, 3.0f}));
  Request pending = world.iallreduce(std::span<float>(data), ReduceOp::kMax);
  EXPECT_TRUE(pending.test());
  world.broadcast(std::span<float>(data), 0);
  EXPECT_EQ(data[1], -2.0f);
  std::vector<float> gathered(3);
  world.allgather(std::span<const float>(data), std::span<float>(gathered));
  EXPECT_EQ(gathered, data);
  world.alltoall(std::span<const float>(data), std::span<float>(gathered));
  EXPECT_EQ(gathered, data);
  world.barrier();
  EXPECT_THROW(world.broadcast(std::span<float>(data), 1), std::invalid_argument);
}

TEST(SingleProcessCommunicator, RecordCollectivesAreCopies) {
  struct Record {
    int32_t key;
    double value;
  };
  Communicator world;
  const std::vector<Record> mine{{3, 0.5}, {1, -2.0}};
  const auto same = [&](const std::vector<Record>& got) {
    ASSERT_EQ(got.size(), mine.size());
    for (size_t i = 0; i < mine.size(); ++i) {
      EXPECT_EQ(got[i].key, mine[i].key);
      EXPECT_EQ(got[i].value, mine[i].value);
    }
  };
  same(world.allgatherv(std::span<const Record>(mine)));
  same(world.gatherv(std::span<const Record>(mine), 0));
  std::vector<Record> received;
  const int counts[1] = {2};
  world.alltoallv(std::span<const Record>(mine), std::span<const int>(counts), &received);
  same(received);
  std::vector<Record> broadcast = mine;
  world.broadcast(std::span<Record>(broadcast), 0);
  same(broadcast);
  const int wrong[1] = {1};
  EXPECT_THROW(world.alltoallv(std::span<const Record>(mine), std::span<const int>(wrong), &received),
               std::invalid_argument);
}

TEST(SingleProcessCommunicator, DataParallelInAWorldOfOneLeavesGradientsAndAgreesOnNan) {
  Communicator world;
  ParameterStore store;
  ParamRef w = store.declare("m.w", {2, 3});
  ParamRef frozen = store.declare("f.w", {4});
  store.set_frozen("f", true);
  DataParallel dp(world, store);
  dp.begin_step(0);
  for (int i = 0; i < 6; ++i) w.grad()[i] = static_cast<float>(i) - 2.5f;
  frozen.grad()[0] = std::nanf("");  // frozen gradients are not looked at
  w.gradient_ready();
  StepOutcome outcome = dp.finish_gradients(0.5f);
  EXPECT_TRUE(outcome.apply) << outcome.reason;
  for (int i = 0; i < 6; ++i) EXPECT_EQ(w.grad()[i], static_cast<float>(i) - 2.5f);
  dp.end_step();
  dp.begin_step(1);
  outcome = dp.finish_gradients(std::nanf(""));
  EXPECT_FALSE(outcome.apply);
  EXPECT_NE(outcome.reason.find("non-finite loss on rank(s) 0"), std::string::npos) << outcome.reason;
  EXPECT_EQ(dp.skipped_steps(), 1);
  dp.end_step();
}

}  // namespace
}  // namespace up::dist
