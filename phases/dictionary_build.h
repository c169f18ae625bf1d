// The distributed dictionary build (ref/uniplanner.md §6; `uniplanner build-dict`).
//
// Pair shards (*.shard) take the path of phases/dictionary_build_shards.h: each rank maps them,
// reads only its record range, and only (bin key, pair index) records travel. For pair .npz
// files and synthetic pairs:
//   1. each rank loads its share of the pairs: pair .npz files are dealt round-robin by file
//      (file f to rank f mod R), synthetic pairs by contiguous index range; a pair's index is its
//      position in the whole input (files in the order given), whichever rank loaded it;
//   2. each rank computes features and bin keys of its pairs;
//   3. pairs move to the rank that owns their bin, hash(bin key) mod R (an all-to-all in rounds
//      of bounded size), so every bin lives on exactly one rank;
//   4. each rank clusters its bins (core/dictionary/trajectory_dictionary.h);
//   5. rank 0 gathers the kept pairs and assembles the dictionary.
// Steps 2-5 use only (bin key, pair index) orders and per-bin seeds, so the dictionary, and the
// file written from it, are byte-identical for any number of ranks.
//
// An error on any rank (unreadable file, NaN pair) is agreed on by all ranks and rethrown on
// every rank, with the failing rank's message, so no rank is left waiting in a collective.
#pragma once

#include "core/dictionary/trajectory_dictionary.h"
#include "dist/communicator.h"

#include <optional>
#include <string>
#include <vector>

namespace up {

struct DictionaryBuildInputs {
  std::vector<std::string> pair_files;  // pair shards (storage/shard.h) or pair .npz files (storage/pair_npz.h), or
  int64_t synthetic_pairs = 0;          // this many synthetic pairs (core/world/unicycle_pairs.h)
  uint64_t synthetic_seed = 1;
};

struct DictionaryBuildTimings {  // seconds on this rank, wall clock
  double load = 0, bin = 0, exchange = 0, cluster = 0, gather = 0, total = 0;
  int64_t pairs_loaded = 0, pairs_clustered = 0;
};

// Collective: every rank calls it. Returns the dictionary on rank 0, nothing on other ranks.
std::optional<TrajectoryDictionary> build_dictionary_across_ranks(const dist::Communicator& comm,
                                                                  const DictionaryBuildInputs& inputs,
                                                                  const DictionaryBuildConfig& config,
                                                                  DictionaryBuildTimings* timings = nullptr);

}  // namespace up
