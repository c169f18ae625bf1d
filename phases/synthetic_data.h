// The data a run trains on, under config.data.dir:
//
//   scenes/train/*.npz, scenes/heldout/*.npz   GameFormer scenes (primary dataset)
//   pairs/train/*.npz,  pairs/heldout/*.npz    auxiliary trajectory pairs (GFTM, dictionary)
//   shards/{scenes,pairs}-{train,heldout}.shard
//                                              both splits packed (storage/shard.h): train for
//                                              phases/training_batches.h, heldout for
//                                              phases/heldout_examples.h; each with a ".source"
//                                              manifest (file names and sizes) of what it holds
//   SYNTHETIC                                  present when the data was generated here; holds the
//                                              data.* configuration it was generated from
//
// When the directory holds no data and data.generate_when_absent is set, rank 0 generates it
// from the synthetic world (core/world/): nuPlan-style scenes (train: world items 0..N-1,
// held-out: items N..N+H-1 of the same seed) and Waymo- and Lyft-style pairs, half each (train
// from the run seed, held-out from seed + 1). Synthetic data generated for other data.* values is
// regenerated.
#pragma once

#include "core/data/scene.h"
#include "core/data/trajectory_pair.h"
#include "phases/run_config.h"
#include "storage/shard.h"

#include <filesystem>
#include <string>
#include <vector>

namespace up::phases {

struct RunData {
  std::vector<Scene> train_scenes, heldout_scenes;
  std::vector<TrajectoryPair> train_pairs, heldout_pairs;
};

// Writes `count` synthetic trajectory pairs to DIRECTORY/pairs_00000.npz, alternating Waymo-style
// and Lyft-style worlds of `seed` (also the GFTM pairs of closed-loop training data).
void write_pairs(const std::string& directory, uint64_t seed, int64_t count);
// Generates the synthetic data when it is absent or stale (call on rank 0 only).
void prepare_synthetic_data(const RunConfig& config);
// Packs scenes/{train,heldout} and pairs/{train,heldout} into their shards (rank 0 only), unless
// the shards' manifests show they already hold exactly those files.
void pack_data_shards(const RunConfig& config);
// The shard of `kind` and `split` ("train" or "heldout"; kScene: scenes/SPLIT, kPair: pairs/SPLIT).
std::string split_shard(const RunConfig& config, storage::ShardKind kind, const std::string& split);
inline std::string training_shard(const RunConfig& config, storage::ShardKind kind) {
  return split_shard(config, kind, "train");
}
// Reads what prepare_synthetic_data wrote (or prepared real data in the same layout). Throws
// std::runtime_error naming the directory when a part is missing.
std::vector<Scene> read_scenes(const RunConfig& config, const std::string& split);
std::vector<TrajectoryPair> read_pairs(const RunConfig& config, const std::string& split);
// The scene .npz files of `directory`, in file-name order; with world_size > 1 only the files
// whose position p has p % world_size == rank. Throws naming the directory when it has none.
std::vector<std::filesystem::path> scene_files(const std::string& directory, int rank = 0, int world_size = 1);

}  // namespace up::phases
