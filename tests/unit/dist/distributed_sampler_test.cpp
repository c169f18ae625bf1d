// DistributedSampler: every rank the same count, disjoint subsets covering the epoch, epochs
// shuffled differently, padding by repetition or drop_last.
#include "dist/distributed_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

namespace up::dist {
namespace {

std::vector<std::vector<int64_t>> all_ranks(int64_t n, int world, bool drop_last, int64_t epoch, bool shuffle = true) {
  std::vector<std::vector<int64_t>> out;
  for (int r = 0; r < world; ++r)
    out.push_back(DistributedSampler({n, world, r, 42, shuffle, drop_last}).indices(epoch));
  return out;
}

TEST(DistributedSampler, RanksGetDisjointEqualSharesCoveringTheEpoch) {
  const auto shares = all_ranks(12, 3, false, 0);
  std::multiset<int64_t> seen;
  for (const auto& share : shares) {
    EXPECT_EQ(share.size(), 4u);
    seen.insert(share.begin(), share.end());
  }
  EXPECT_EQ(seen.size(), 12u);
  for (int64_t i = 0; i < 12; ++i) EXPECT_EQ(seen.count(i), 1u) << i;
}

TEST(DistributedSampler, PaddingRepeatsTheFirstIndicesOfThePermutation) {
  const auto shares = all_ranks(10, 4, false, 3);  // 10 -> 12: two repeats
  std::multiset<int64_t> seen;
  for (const auto& share : shares) {
    EXPECT_EQ(share.size(), 3u);
    seen.insert(share.begin(), share.end());
  }
  for (int64_t i = 0; i < 10; ++i) EXPECT_GE(seen.count(i), 1u) << i;
  EXPECT_EQ(seen.size(), 12u);
  // The padded positions are the last ones of ranks 2 and 3 and repeat ranks 0 and 1's first.
  EXPECT_EQ(shares[2][2], shares[0][0]);
  EXPECT_EQ(shares[3][2], shares[1][0]);
  EXPECT_TRUE(DistributedSampler({10, 4, 2, 42, true, false}).is_padding(2));
  EXPECT_FALSE(DistributedSampler({10, 4, 1, 42, true, false}).is_padding(2));
}

TEST(DistributedSampler, DropLastCutsToAMultipleOfTheWorld) {
  const auto shares = all_ranks(10, 4, true, 0);
  std::set<int64_t> seen;
  for (const auto& share : shares) {
    EXPECT_EQ(share.size(), 2u);
    seen.insert(share.begin(), share.end());
  }
  EXPECT_EQ(seen.size(), 8u);  // no repeats
  EXPECT_EQ(DistributedSampler({10, 4, 0, 0, true, true}).steps_per_epoch(3), 1);
  EXPECT_EQ(DistributedSampler({10, 4, 0, 0, true, false}).steps_per_epoch(2), 2);
}

TEST(DistributedSampler, EpochsShuffleDifferentlyAndReproducibly) {
  const auto epoch0 = all_ranks(100, 2, false, 0);
  EXPECT_EQ(epoch0, all_ranks(100, 2, false, 0));
  EXPECT_NE(epoch0, all_ranks(100, 2, false, 1));
  const auto ordered = all_ranks(6, 2, false, 5, false);
  EXPECT_EQ(ordered[0], (std::vector<int64_t>{0, 2, 4}));
  EXPECT_EQ(ordered[1], (std::vector<int64_t>{1, 3, 5}));
}

TEST(DistributedSampler, BadConfigurationsAreRefusedWithTheReason) {
  EXPECT_THROW(DistributedSampler({10, 2, 2, 0, true, false}), std::invalid_argument);
  EXPECT_THROW(DistributedSampler({3, 4, 0, 0, true, true}), std::invalid_argument);
  EXPECT_THROW(DistributedSampler({-1, 1, 0, 0, true, false}), std::invalid_argument);
}

}  // namespace
}  // namespace up::dist
