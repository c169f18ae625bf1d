// Without mpirun the communicator is a world of one that never calls MPI: collectives are the
// identity and the training code needs no second path.
#include "dist/communicator.h"

#include <gtest/gtest.h>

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
  world.allreduce(std::span<float>(data), ReduceOp::sum);
  EXPECT_EQ(data, (std::vector<float>{1.5f, -2.0f, 3.0f}));
  Request pending = world.iallreduce(std::span<float>(data), ReduceOp::max);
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

}  // namespace
}  // namespace up::dist
