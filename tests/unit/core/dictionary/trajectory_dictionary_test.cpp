// The in-memory dictionary build (paper Algorithm 1): representative selection, determinism,
// independence from how the pairs are split into bins-owning shares, and bad inputs.
#include "core/dictionary/trajectory_dictionary.h"

#include "core/world/unicycle_pairs.h"
#include "tests/common/dictionary_expectations.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace up {
namespace {

std::vector<TrajectoryPair> synthetic_pairs(int64_t n, uint64_t seed) { return generate_synthetic_pairs({n, seed}); }

// What phases/dictionary_build.cpp does across R ranks, in one process: contiguous shares are
// binned, every bin goes to rank hash(key) % R, each rank clusters its bins, the kept pairs meet.
TrajectoryDictionary build_as_if_on_ranks(const std::vector<TrajectoryPair>& pairs, int ranks,
                                          const DictionaryBuildConfig& config) {
  std::vector<std::vector<BinnedPair>> owned(ranks);
  std::vector<SourceMotionStatistics> rank_motion(ranks);
  const int64_t n = static_cast<int64_t>(pairs.size());
  for (int r = ranks - 1; r >= 0; --r)  // reversed, so arrival order differs from pair order
    for (int64_t i = n * r / ranks; i < n * (r + 1) / ranks; ++i) {
      BinnedPair binned{pairs[i], i};
      bin_pair(binned, config);
      add_input_motion(rank_motion[r], std::span<const BinnedPair>(&binned, 1), config.motion);
      owned[bin_key_hash(binned.key) % ranks].push_back(binned);
    }
  std::vector<BinnedPair> kept;
  int64_t bins = 0;
  for (int r = 0; r < ranks; ++r) {
    std::vector<BinnedPair> part = cluster_bins(owned[r], config, &bins);
    kept.insert(kept.end(), part.begin(), part.end());
  }
  std::vector<int64_t> counts = flatten_motion_counts(rank_motion[0]);  // summed, as MPI_Allreduce does
  for (int r = 1; r < ranks; ++r) {
    const std::vector<int64_t> part = flatten_motion_counts(rank_motion[r]);
    for (size_t i = 0; i < counts.size(); ++i) counts[i] += part[i];
  }
  const SourceMotionStatistics input_motion = unflatten_motion_counts(counts);
  return assemble_dictionary(std::move(kept), n, bins, input_motion, config);
}

TEST(TrajectoryDictionary, DoesNotDependOnHowBinsAreSplitAcrossRanks) {
  const std::vector<TrajectoryPair> pairs = synthetic_pairs(3000, 5);
  const DictionaryBuildConfig config;
  const TrajectoryDictionary one = build_trajectory_dictionary(pairs, config);
  EXPECT_GT(one.size(), 100);
  EXPECT_LT(one.size(), 3000);
  expect_same_dictionary(one, build_as_if_on_ranks(pairs, 2, config));
  expect_same_dictionary(one, build_as_if_on_ranks(pairs, 3, config));
}

TEST(TrajectoryDictionary, EntriesAreOrderedAndAtMostFourPerBin) {
  const TrajectoryDictionary d = build_trajectory_dictionary(synthetic_pairs(2000, 6), {});
  for (int64_t i = 1; i < d.size(); ++i) {
    const bool ordered = d.bin_keys[i - 1] < d.bin_keys[i] ||
                         (d.bin_keys[i - 1] == d.bin_keys[i] && d.pair_indices[i - 1] < d.pair_indices[i]);
    EXPECT_TRUE(ordered) << "entry " << i;
  }
  for (int64_t i = 0; i < d.size(); ++i) EXPECT_LE(std::count(d.bin_keys.begin(), d.bin_keys.end(), d.bin_keys[i]), 4);
  EXPECT_LE(d.bins, d.size());
  // The statistics are those of the entries' features.
  double mean_speed = 0;
  for (int64_t i = 0; i < d.size(); ++i) mean_speed += d.features.at({i, 1});
  EXPECT_NEAR(d.feature_mean[1], mean_speed / d.size(), 1e-4);
}

// One bin, two history clusters and two future clusters that pair up crosswise: the four pairs
// nearest to the four centroids are kept.
TEST(TrajectoryDictionary, KeepsThePairNearestToEachCentroid) {
  const int64_t n = 40;
  std::vector<float> histories(n * 100), futures(n * 240);
  Rng rng(2);
  for (int64_t i = 0; i < n; ++i) {
    for (int j = 0; j < 100; ++j) histories[i * 100 + j] = (i % 2 ? 10.0f : 0.0f) + 0.1f * rng.normal();
    for (int j = 0; j < 240; ++j) futures[i * 240 + j] = (i % 4 < 2 ? -5.0f : 5.0f) + 0.1f * rng.normal();
  }
  const std::vector<int64_t> kept = select_bin_representatives(histories.data(), futures.data(), n, BinKey{}, {});
  ASSERT_GE(kept.size(), 2u);
  ASSERT_LE(kept.size(), 4u);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  // Brute force: for each group's mean, the nearest row of that space must be kept.
  auto nearest_to_group_mean = [&](const std::vector<float>& x, int d, auto in_group) {
    std::vector<double> mean(d, 0.0);
    int count = 0;
    for (int64_t i = 0; i < n; ++i)
      if (in_group(i)) {
        for (int j = 0; j < d; ++j) mean[j] += x[i * d + j];
        ++count;
      }
    int64_t best = -1;
    double best_distance = 1e300;
    for (int64_t i = 0; i < n; ++i) {
      double s = 0;
      for (int j = 0; j < d; ++j) s += std::pow(x[i * d + j] - mean[j] / count, 2);
      if (s < best_distance) best_distance = s, best = i;
    }
    return best;
  };
  for (int odd = 0; odd < 2; ++odd) {
    const int64_t h = nearest_to_group_mean(histories, 100, [&](int64_t i) { return i % 2 == odd; });
    const int64_t f = nearest_to_group_mean(futures, 240, [&](int64_t i) { return (i % 4 < 2) == (odd == 0); });
    EXPECT_NE(std::find(kept.begin(), kept.end(), h), kept.end()) << "history representative " << h;
    EXPECT_NE(std::find(kept.begin(), kept.end(), f), kept.end()) << "future representative " << f;
  }
}

TEST(TrajectoryDictionary, SmallBinsKeepEveryPairAndDuplicatesOnce) {
  std::vector<float> history(100, 1.0f), future(240, 2.0f);
  EXPECT_EQ(select_bin_representatives(history.data(), future.data(), 1, BinKey{}, {}), (std::vector<int64_t>{0}));
  std::vector<float> histories(300, 1.0f), futures(720, 2.0f);  // three identical pairs
  const std::vector<int64_t> kept = select_bin_representatives(histories.data(), futures.data(), 3, BinKey{}, {});
  EXPECT_FALSE(kept.empty());
  EXPECT_TRUE(std::adjacent_find(kept.begin(), kept.end()) == kept.end());
}

TEST(TrajectoryDictionary, TheSeedChangesOnlyTheClustering) {
  const std::vector<TrajectoryPair> pairs = synthetic_pairs(1500, 7);
  DictionaryBuildConfig other;
  other.seed = 99;
  const TrajectoryDictionary a = build_trajectory_dictionary(pairs, {}), b = build_trajectory_dictionary(pairs, other);
  EXPECT_EQ(a.bins, b.bins);
  expect_same_dictionary(a, build_trajectory_dictionary(pairs, {}));
}

TEST(TrajectoryDictionary, BadInputsGiveClearErrors) {
  EXPECT_THROW(build_trajectory_dictionary({}, {}), std::invalid_argument);
  std::vector<TrajectoryPair> pairs = synthetic_pairs(10, 8);
  pairs[7].history[3 * 5 + 2] = NAN;
  try {
    build_trajectory_dictionary(pairs, {});
    FAIL() << "a NaN pair was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pair 7: history[3][2] is not finite"), std::string::npos) << e.what();
  }
  pairs = synthetic_pairs(10, 8);
  pairs[2].future[79 * 3 + 1] = INFINITY;
  EXPECT_THROW(build_trajectory_dictionary(pairs, {}), std::invalid_argument);
}

}  // namespace
}  // namespace up
