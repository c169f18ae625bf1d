// The distributed dictionary build from pair shards (storage/shard.h), memory-mapped on every rank:
//
//   1. pair i is record i over all shards (in the order given); rank r reads, checks and bins
//      only the contiguous range [N·r/R, N·(r+1)/R);
//   2. ranks share their bins' sizes and assign whole bins to ranks, largest first, each to the
//      least-loaded rank (ties: lower key, lower rank), so the clustering work is balanced;
//   3. only (bin key, pair index) records travel to the owning rank (32 bytes a pair, not the
//      1,364 of a pair's trajectories); the owner reads its bins' trajectories from the shards;
//   4. each rank clusters its bins; rank 0 gathers the kept (key, index) records, reads those
//      pairs and assembles the dictionary.
// As with pair .npz files, only (bin key, pair index) orders and per-bin seeds reach the result,
// so the file is byte-identical for any rank count, and identical to the one built from the .npz
// files the shards were packed from (same pairs in the same order).
#pragma once

#include "phases/dictionary_build.h"

namespace up {

// Collective. Returns the dictionary on rank 0, nothing on other ranks.
std::optional<TrajectoryDictionary> build_dictionary_from_shards(const dist::Communicator& comm,
                                                                 const std::vector<std::string>& shard_files,
                                                                 const DictionaryBuildConfig& config,
                                                                 DictionaryBuildTimings* timings);

}  // namespace up
