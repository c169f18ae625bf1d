// Retrieval (ref/uniplanner.md §7) against a brute-force double-precision evaluation of the same
// score, one query and one entry at a time (small, world-sized and one-group dictionaries, K
// below and above a group of 32); tie-breaking; the (B, K, 80, 3) candidate tensor.
#include "core/dictionary/dictionary_retrieval.h"

#include "core/world/synthetic_dataset.h"
#include "core/world/unicycle_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace up {
namespace {

TrajectoryDictionary small_dictionary() {
  return build_trajectory_dictionary(generate_synthetic_pairs({1500, 21}), {});
}

Tensor query_histories(int64_t n, uint64_t seed) {
  const std::vector<TrajectoryPair> pairs = generate_synthetic_pairs({n, seed});
  Tensor histories({n, 20, 5});
  for (int64_t i = 0; i < n; ++i)
    std::copy(pairs[i].history.begin(), pairs[i].history.end(), histories.data() + i * 100);
  return histories;
}

// Scores of every entry for one query, straight from the definition, in double.
std::vector<double> brute_force_scores(const TrajectoryDictionary& d, const float* query, double alpha) {
  const MotionFeatures qf = compute_motion_features(query, d.config.features);
  std::vector<double> zq(5), cosine(d.size()), distance(d.size());
  for (int j = 0; j < 5; ++j) zq[j] = (qf[j] - d.feature_mean[j]) / d.feature_std[j];
  for (int64_t i = 0; i < d.size(); ++i) {
    double dot = 0, nq = 0, ni = 0, sq = 0;
    for (int j = 0; j < 5; ++j) {
      const double zi = (d.features[i * 5 + j] - d.feature_mean[j]) / d.feature_std[j];
      dot += zq[j] * zi, nq += zq[j] * zq[j], ni += zi * zi;
    }
    cosine[i] = nq > 0 && ni > 0 ? dot / std::sqrt(nq * ni) : 0.0;
    for (int j = 0; j < 100; ++j) sq += std::pow(static_cast<double>(query[j]) - d.histories[i * 100 + j], 2);
    distance[i] = std::sqrt(sq);
  }
  const double largest = *std::max_element(distance.begin(), distance.end());
  std::vector<double> score(d.size());
  for (int64_t i = 0; i < d.size(); ++i)
    score[i] = alpha * (1 + cosine[i]) / 2 - (1 - alpha) * (largest > 0 ? distance[i] / largest : 0.0);
  return score;
}

std::vector<TrajectoryPair> world_pairs(int64_t n, uint64_t seed) {
  std::vector<TrajectoryPair> pairs;
  for (uint64_t world = 0; static_cast<int64_t>(pairs.size()) < n; ++world) {
    const std::vector<TrajectoryPair> more =
        world::generate_pairs(world % 2 ? world::DatasetStyle::kLyft : world::DatasetStyle::kWaymo, seed, world);
    pairs.insert(pairs.end(), more.begin(), more.end());
  }
  pairs.resize(n);
  return pairs;
}

// Every query's top K equals the brute-force one (up to float ties), for each setting (K < M).
void expect_brute_force_results(const TrajectoryDictionary& d, const Tensor& queries,
                                const std::vector<RetrievalConfig>& configs = {
                                    {9, 0.3f}, {4, 0.9f}, {1, 0.0f}, {3, 1.0f}}) {
  const DictionaryRetriever retriever(d);
  for (const RetrievalConfig& config : configs) {
    const RetrievalResult r = retriever.retrieve(queries, config);
    const int k = config.top_k;
    for (int64_t q = 0; q < queries.dim(0); ++q) {
      const std::vector<double> score = brute_force_scores(d, queries.data() + q * 100, config.alpha);
      std::vector<int64_t> order(d.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return score[a] > score[b]; });
      for (int j = 0; j < k; ++j) {
        const int32_t got = r.indices[q * k + j];
        EXPECT_NEAR(r.scores[q * k + j], score[order[j]], 1e-5) << "query " << q << " rank " << j;
        EXPECT_NEAR(score[got], score[order[j]], 1e-5) << "query " << q << " rank " << j;  // equal up to float ties
        const bool clear_gap = std::abs(score[order[j]] - score[order[j + 1]]) > 1e-4 &&
                               (j == 0 || std::abs(score[order[j]] - score[order[j - 1]]) > 1e-4);
        if (clear_gap) {
          EXPECT_EQ(got, order[j]) << "query " << q << " rank " << j;
        }
      }
    }
  }
}

TEST(DictionaryRetrieval, MatchesBruteForce) {
  expect_brute_force_results(small_dictionary(), query_histories(300, 77));  // several query blocks
}

// World pairs (core/world) give a dictionary of many entry groups whose bounds prune most of
// them; queries from another world seed.
TEST(DictionaryRetrieval, MatchesBruteForceOnWorldPairs) {
  const TrajectoryDictionary d = build_trajectory_dictionary(world_pairs(40000, 5), {});
  ASSERT_GT(d.size(), 100 * 32);
  const std::vector<TrajectoryPair> pairs = world_pairs(400, 6);
  Tensor queries({400, 20, 5});
  for (int64_t i = 0; i < 400; ++i)
    std::copy(pairs[i].history.begin(), pairs[i].history.end(), queries.data() + i * 100);
  expect_brute_force_results(d, queries);
}

// K beyond one group of 32 entries: τ comes from lower bounds spread over several groups.
TEST(DictionaryRetrieval, MatchesBruteForceForKLargerThanAGroup) {
  const TrajectoryDictionary d = small_dictionary();
  ASSERT_GT(d.size(), 200);
  expect_brute_force_results(d, query_histories(60, 80), {{33, 0.3f}, {100, 0.6f}});
}

// Fewer entries than one group (a single, padded group), and queries that are entries.
TEST(DictionaryRetrieval, MatchesBruteForceOnADictionaryOfOnePartialGroup) {
  const TrajectoryDictionary d = build_trajectory_dictionary(generate_synthetic_pairs({12, 23}), {});
  ASSERT_GT(d.size(), 4);
  ASSERT_LT(d.size(), 32);
  const int top = static_cast<int>(d.size()) - 1;
  expect_brute_force_results(d, query_histories(40, 81), {{top, 0.3f}, {2, 0.0f}, {1, 1.0f}});
  Tensor entries({d.size(), 20, 5});
  std::copy(d.histories.data(), d.histories.data() + d.histories.numel(), entries.data());
  expect_brute_force_results(d, entries, {{3, 0.3f}});
}

TEST(DictionaryRetrieval, CandidateFuturesAreTheRetrievedEntriesFutures) {
  const TrajectoryDictionary d = small_dictionary();
  const DictionaryRetriever retriever(d);
  const Tensor queries = query_histories(5, 78);
  const RetrievalResult r = retriever.retrieve(queries, {});
  ASSERT_EQ(r.futures.shape(), (Shape{5, 9, 80, 3}));
  ASSERT_EQ(r.scores.shape(), (Shape{5, 9}));
  for (int64_t q = 0; q < 5; ++q)
    for (int j = 0; j < 9; ++j) {
      EXPECT_TRUE(std::equal(r.futures.data() + (q * 9 + j) * 240, r.futures.data() + (q * 9 + j + 1) * 240,
                             d.futures.data() + r.indices[q * 9 + j] * 240));
      if (j > 0) {
        EXPECT_GE(r.scores[q * 9 + j - 1], r.scores[q * 9 + j]);
      }
    }
  // retrieve_into on buffers another batch of the same size filled first (as the simulator and
  // the phase-III trainer reuse them) gives the same result.
  RetrievalResult reused = retriever.retrieve(query_histories(5, 79), {});
  retriever.retrieve_into(queries, {}, &reused);
  EXPECT_EQ(reused.indices, r.indices);
  EXPECT_EQ(reused.futures.values(), r.futures.values());
}

TEST(DictionaryRetrieval, TiesGoToTheLowerEntry) {
  TrajectoryDictionary d = small_dictionary();
  // Entries 3 and 10 become copies of entry 5: identical scores for every query.
  for (int64_t copy : {3, 10}) {
    std::copy_n(d.histories.data() + 5 * 100, 100, d.histories.data() + copy * 100);
    std::copy_n(d.features.data() + 5 * 5, 5, d.features.data() + copy * 5);
  }
  const DictionaryRetriever retriever(d);
  Tensor query({1, 20, 5});
  std::copy_n(d.histories.data() + 5 * 100, 100, query.data());
  const RetrievalResult r = retriever.retrieve(query, {3, 0.3f});
  EXPECT_EQ(r.indices, (std::vector<int32_t>{3, 5, 10}));
}

TEST(DictionaryRetrieval, BadQueriesAndSettingsThrow) {
  const DictionaryRetriever retriever(small_dictionary());
  Tensor queries = query_histories(3, 79);
  EXPECT_THROW(retriever.retrieve(queries, {0, 0.3f}), std::invalid_argument);
  EXPECT_THROW(retriever.retrieve(queries, {static_cast<int>(retriever.size()) + 1, 0.3f}), std::invalid_argument);
  EXPECT_THROW(retriever.retrieve(queries, {9, 1.5f}), std::invalid_argument);
  EXPECT_THROW(retriever.retrieve(Tensor({3, 20, 3}), {}), std::invalid_argument);
  queries[150] = NAN;
  EXPECT_THROW(retriever.retrieve(queries, {}), std::invalid_argument);
}

}  // namespace
}  // namespace up
