#include "tests/common/dictionary_expectations.h"

#include <gtest/gtest.h>

namespace up {

void expect_same_dictionary(const TrajectoryDictionary& a, const TrajectoryDictionary& b) {
  EXPECT_EQ(a.pair_indices, b.pair_indices);
  EXPECT_EQ(a.bin_keys, b.bin_keys);
  EXPECT_EQ(a.sources, b.sources);
  EXPECT_EQ(a.histories.shape(), b.histories.shape());
  EXPECT_EQ(a.histories.values(), b.histories.values());
  EXPECT_EQ(a.futures.values(), b.futures.values());
  EXPECT_EQ(a.features.values(), b.features.values());
  EXPECT_EQ(a.feature_mean, b.feature_mean);
  EXPECT_EQ(a.feature_std, b.feature_std);
  EXPECT_EQ(a.input_pairs, b.input_pairs);
  EXPECT_EQ(a.bins, b.bins);
  EXPECT_EQ(a.config.seed, b.config.seed);
  EXPECT_EQ(a.config.resolution, b.config.resolution);
  EXPECT_EQ(a.config.kmeans.max_iterations, b.config.kmeans.max_iterations);
  EXPECT_EQ(a.config.kmeans.tolerance, b.config.kmeans.tolerance);
}

}  // namespace up
