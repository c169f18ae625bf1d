// Collectives of dist/communicator.h against closed forms, under mpirun -np 2 (any size works).
#include "tests/common/test_world.h"

#include <gtest/gtest.h>

#include <numeric>
#include <vector>

namespace up::dist {
namespace {

using up::testing::test_world;

TEST(Communicator, IsStartedUnderMpirunWithTwoRanks) {
  const Communicator& world = test_world();
  EXPECT_TRUE(world.uses_mpi());
  EXPECT_GE(world.size(), 2);
  EXPECT_GE(world.rank(), 0);
  EXPECT_LT(world.rank(), world.size());
  EXPECT_TRUE(world.thread_multiple());
}

TEST(Communicator, AllreduceSumMinMaxOnOddSizes) {
  const Communicator& world = test_world();
  const int r = world.rank(), n = world.size();
  for (size_t count : {size_t{1}, size_t{7}, size_t{1001}, size_t{65537}}) {
    std::vector<float> sum(count), low(count), high(count);
    for (size_t i = 0; i < count; ++i) {
      sum[i] = static_cast<float>(r + 1) * static_cast<float>(i % 97);
      low[i] = high[i] = static_cast<float>(r * 10 + static_cast<int>(i % 5));
    }
    world.allreduce(std::span<float>(sum), ReduceOp::kSum);
    world.allreduce(std::span<float>(low), ReduceOp::kMin);
    world.allreduce(std::span<float>(high), ReduceOp::kMax);
    const float ranks_sum = static_cast<float>(n * (n + 1) / 2);  // sum of (r + 1)
    for (size_t i = 0; i < count; ++i) {
      ASSERT_EQ(sum[i], ranks_sum * static_cast<float>(i % 97)) << "count " << count << " i " << i;
      ASSERT_EQ(low[i], static_cast<float>(i % 5)) << "count " << count << " i " << i;
      ASSERT_EQ(high[i], static_cast<float>((n - 1) * 10 + static_cast<int>(i % 5)));
    }
  }
  EXPECT_EQ(world.allreduce(int64_t{r}, ReduceOp::kSum), int64_t{n} * (n - 1) / 2);
  EXPECT_EQ(world.allreduce(uint64_t{1} << r, ReduceOp::kMax), uint64_t{1} << (n - 1));
}

TEST(Communicator, NonBlockingAllreduceMatchesBlocking) {
  const Communicator& world = test_world();
  std::vector<float> a(12345), b(12345);
  for (size_t i = 0; i < a.size(); ++i) a[i] = b[i] = static_cast<float>(world.rank()) + 0.5f * i;
  Request pending = world.iallreduce(std::span<float>(a), ReduceOp::kSum);
  world.allreduce(std::span<float>(b), ReduceOp::kSum);  // overlapping collectives, issued in order
  pending.wait();
  EXPECT_TRUE(pending.done());
  EXPECT_EQ(a, b);
}

TEST(Communicator, BroadcastFromEveryRoot) {
  const Communicator& world = test_world();
  for (int root = 0; root < world.size(); ++root) {
    std::vector<double> data(5, static_cast<double>(world.rank()));
    world.broadcast(std::span<double>(data), root);
    EXPECT_EQ(data, std::vector<double>(5, static_cast<double>(root)));
  }
  EXPECT_THROW(world.broadcast(std::span<double>(), world.size()), std::invalid_argument);
}

TEST(Communicator, AllgatherPutsRankBlocksInRankOrder) {
  const Communicator& world = test_world();
  const int64_t send[3] = {world.rank(), 10 + world.rank(), 20 + world.rank()};
  std::vector<int64_t> received(3 * static_cast<size_t>(world.size()));
  world.allgather(std::span<const int64_t>(send), std::span<int64_t>(received));
  for (int r = 0; r < world.size(); ++r)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(received[static_cast<size_t>(3 * r + k)], 10 * k + r);
  std::vector<int64_t> wrong(2);
  EXPECT_THROW(world.allgather(std::span<const int64_t>(send), std::span<int64_t>(wrong)), std::invalid_argument);
}

TEST(Communicator, AlltoallTransposesBlocks) {
  const Communicator& world = test_world();
  const int n = world.size(), me = world.rank();
  std::vector<int32_t> send(2 * static_cast<size_t>(n)), received(send.size());
  for (int to = 0; to < n; ++to)  // block `to` carries (me, to) twice
    send[2 * to] = send[2 * to + 1] = 100 * me + to;
  world.alltoall(std::span<const int32_t>(send), std::span<int32_t>(received));
  for (int from = 0; from < n; ++from) {
    EXPECT_EQ(received[2 * from], 100 * from + me);
    EXPECT_EQ(received[2 * from + 1], 100 * from + me);
  }
}

// A record that is no MPI type: it travels as its bytes.
struct Record {
  int32_t rank;
  int32_t index;
  double value;
};

// Rank r contributes r + 1 records (rank 0: one, rank 1: two, ...).
std::vector<Record> records_of(int rank) {
  std::vector<Record> mine;
  for (int i = 0; i <= rank; ++i) mine.push_back({rank, i, 0.5 * rank + i});
  return mine;
}

void expect_all_ranks_records(const std::vector<Record>& all, int ranks) {
  size_t k = 0;
  for (int r = 0; r < ranks; ++r)
    for (int i = 0; i <= r; ++i, ++k) {
      ASSERT_LT(k, all.size());
      EXPECT_EQ(all[k].rank, r);
      EXPECT_EQ(all[k].index, i);
      EXPECT_EQ(all[k].value, 0.5 * r + i);
    }
  EXPECT_EQ(k, all.size());
}

TEST(Communicator, AllgathervConcatenatesRecordsOfUnequalCountsInRankOrder) {
  const Communicator& world = test_world();
  const std::vector<Record> mine = records_of(world.rank());
  expect_all_ranks_records(world.allgatherv(std::span<const Record>(mine)), world.size());
}

TEST(Communicator, GathervDeliversRecordsOnTheRootOnly) {
  const Communicator& world = test_world();
  const std::vector<Record> mine = records_of(world.rank());
  for (int root = 0; root < world.size(); ++root) {
    const std::vector<Record> all = world.gatherv(std::span<const Record>(mine), root);
    if (world.rank() == root) expect_all_ranks_records(all, world.size());
    else EXPECT_TRUE(all.empty());
  }
  EXPECT_THROW(world.gatherv(std::span<const Record>(mine), world.size()), std::invalid_argument);
}

TEST(Communicator, AlltoallvSendsEachRankItsRecordsAndReusesTheReceiveBuffer) {
  const Communicator& world = test_world();
  const int n = world.size(), me = world.rank();
  std::vector<Record> send;
  std::vector<int> counts(n);
  for (int to = 0; to < n; ++to) {  // to rank `to`: to + me + 1 records (me, k, to)
    counts[to] = to + me + 1;
    for (int k = 0; k < counts[to]; ++k) send.push_back({me, k, static_cast<double>(to)});
  }
  std::vector<Record> received(1000);  // larger than needed: resized, its memory kept
  const Record* memory = received.data();
  world.alltoallv(std::span<const Record>(send), std::span<const int>(counts), &received);
  EXPECT_EQ(received.data(), memory);
  size_t k = 0;
  for (int from = 0; from < n; ++from)
    for (int i = 0; i < me + from + 1; ++i, ++k) {
      ASSERT_LT(k, received.size());
      EXPECT_EQ(received[k].rank, from);
      EXPECT_EQ(received[k].index, i);
      EXPECT_EQ(received[k].value, static_cast<double>(me));
    }
  EXPECT_EQ(k, received.size());
  counts[0] += 1;  // no longer adds up to send.size()
  EXPECT_THROW(world.alltoallv(std::span<const Record>(send), std::span<const int>(counts), &received),
               std::invalid_argument);
}

TEST(Communicator, BroadcastsAndAlltoallsRecords) {
  const Communicator& world = test_world();
  std::vector<Record> one{{world.rank(), 7, 1.25 * world.rank()}};
  world.broadcast(std::span<Record>(one), world.size() - 1);
  EXPECT_EQ(one[0].rank, world.size() - 1);
  EXPECT_EQ(one[0].value, 1.25 * (world.size() - 1));
  std::vector<Record> send(world.size()), received(world.size());
  for (int to = 0; to < world.size(); ++to) send[to] = {world.rank(), to, 0.0};
  world.alltoall(std::span<const Record>(send), std::span<Record>(received));
  for (int from = 0; from < world.size(); ++from) {
    EXPECT_EQ(received[from].rank, from);
    EXPECT_EQ(received[from].index, world.rank());
  }
}

TEST(Communicator, BarrierReturnsOnEveryRank) {
  test_world().barrier();
  SUCCEED();
}

}  // namespace
}  // namespace up::dist
