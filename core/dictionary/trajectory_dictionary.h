// The history-future trajectory dictionary (paper Algorithm 1; ref/uniplanner.md §6), built in memory.
//
//   1. every pair gets its motion features F (motion_features.h) and bin key floor(F ⊘ r) (binning.h);
//   2. pairs are ordered by (bin key, pair index): the pair index is the pair's position in the
//      whole input, so the order does not depend on how the input was split across ranks;
//   3. in each non-empty bin, k-means (kmeans.h, seeded from the build seed and the bin key) runs
//      on the flattened histories and separately on the flattened futures; the pair nearest to
//      each centroid is kept (ties: lowest pair index; a pair kept twice is kept once); a bin with
//      fewer pairs than clusters keeps all of them;
//   4. the kept pairs, ordered by (bin key, pair index), are the entries; their features' mean
//      and std are the standardisation statistics that retrieval uses.
// Steps 1, 3 and 4 are separate functions so that phases/dictionary_build.cpp can run them on
// ranks that each own whole bins; build_trajectory_dictionary() runs them all in one process.
#pragma once

#include "core/data/motion_statistics.h"
#include "core/data/trajectory_pair.h"
#include "core/dictionary/binning.h"
#include "core/dictionary/kmeans.h"
#include "core/dictionary/motion_features.h"
#include "core/tensor/tensor.h"

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace up {

struct DictionaryBuildConfig {
  MotionFeatureConfig features;
  BinResolution resolution = kPaperBinResolution;
  KMeansConfig kmeans;       // n_clusters = 2, as the paper
  uint64_t seed = 20241214;  // k-means++ seed; each bin uses (seed, bin key)
  MotionThresholds motion;   // motion types of the Table 1 counts (core/data/motion_type.h)
};

inline constexpr int kPairSources = 4;                                      // PairSource codes 0..3
using SourceMotionStatistics = std::array<MotionStatistics, kPairSources>;  // indexed by PairSource

// One input pair with what binning computed for it. Trivially copyable (ranks exchange it as bytes).
struct BinnedPair {
  TrajectoryPair pair;
  int64_t pair_index = 0;  // position in the whole input
  MotionFeatures features{};
  BinKey key{};
};

// A pair's place in the build without its trajectories: what ranks exchange when every rank can
// read any pair itself (memory-mapped shards). Trivially copyable.
struct BinnedIndex {
  BinKey key{};
  int64_t pair_index = 0;
};

struct TrajectoryDictionary {
  DictionaryBuildConfig config;
  Tensor histories;                     // (M, 20, 5)
  Tensor futures;                       // (M, 80, 3)
  Tensor features;                      // (M, 5) raw motion features
  std::vector<BinKey> bin_keys;         // (M)
  std::vector<int64_t> pair_indices;    // (M) each entry's position in the input
  std::vector<PairSource> sources;      // (M)
  MotionFeatures feature_mean{};        // over the entries
  MotionFeatures feature_std{};         // population std over the entries; 1 where it is < 1e-6
  int64_t input_pairs = 0;              // pairs the dictionary was built from
  int64_t bins = 0;                     // non-empty bins among them
  SourceMotionStatistics input_motion;  // motion types of the input pairs, per source (Table 1 rows)
  MotionStatistics entry_motion;        // motion types of the entries (Table 1 "Dictionary" row)

  int64_t size() const { return static_cast<int64_t>(pair_indices.size()); }
};

// Fills features and key of binned.pair. Throws std::invalid_argument naming the pair index and
// the offending (step, column) when the pair holds a NaN or infinity.
void bin_pair(BinnedPair& binned, const DictionaryBuildConfig& config);

// Positions into `pairs`, ordered by (bin key, pair index).
std::vector<int64_t> order_by_bin(std::span<const BinnedPair> pairs);

// One bin's representatives: histories (N, 100), futures (N, 240) of the bin's pairs in pair-index
// order; returns the kept rows, ascending.
std::vector<int64_t> select_bin_representatives(const float* histories, const float* futures, int64_t n,
                                                const BinKey& key, const DictionaryBuildConfig& config);

// Copies the pair at `position` of a bin-ordered run into history (100) and future (240).
using BinPairReader = std::function<void(int64_t position, float* history, float* future)>;

// Runs select_bin_representatives over every bin of `sorted`, which is in (bin key, pair index)
// order; returns the positions of the kept pairs in `sorted`, ascending, and adds the number of
// bins to *bins.
std::vector<int64_t> cluster_sorted_bins(std::span<const BinnedIndex> sorted, const BinPairReader& read,
                                         const DictionaryBuildConfig& config, int64_t* bins);

// (bin key, pair index) order, the order of everything the build produces (inline: the sorts call it
// for every comparison).
inline bool bin_then_index_less(const BinnedIndex& a, const BinnedIndex& b) {
  return !same_bin(a.key, b.key) ? bin_key_less(a.key, b.key) : a.pair_index < b.pair_index;
}

// Runs select_bin_representatives over every bin of `pairs` (any order); returns the kept pairs
// ordered by (bin key, pair index) and adds the number of bins to *bins.
std::vector<BinnedPair> cluster_bins(std::span<const BinnedPair> pairs, const DictionaryBuildConfig& config,
                                     int64_t* bins);

// Adds the pairs' motion types to their source's statistics.
void add_input_motion(SourceMotionStatistics& statistics, std::span<const BinnedPair> pairs,
                      const MotionThresholds& thresholds);

// The counts of all sources as one flat vector (pairs, history, future, transitions per source),
// so ranks can sum them with one all-reduce; and back (dataset names from the source codes).
std::vector<int64_t> flatten_motion_counts(const SourceMotionStatistics& statistics);
SourceMotionStatistics unflatten_motion_counts(std::span<const int64_t> counts);

// Entries from the kept pairs (any order; they are sorted here) plus the statistics; input_motion
// holds the motion types of all input pairs (add_input_motion, summed over ranks).
TrajectoryDictionary assemble_dictionary(std::vector<BinnedPair> kept, int64_t input_pairs, int64_t bins,
                                         const SourceMotionStatistics& input_motion,
                                         const DictionaryBuildConfig& config);

// All of the above in one process; pair i has pair index i. Throws on no pairs or bad pairs.
TrajectoryDictionary build_trajectory_dictionary(std::span<const TrajectoryPair> pairs,
                                                 const DictionaryBuildConfig& config);

}  // namespace up
