// The held-out examples of a phase, read chunk by chunk, so that only the chunk being evaluated
// is ever in memory (a held-out scene is 25,757 floats, 103 KB):
//   from a packed shard    a training run's shards/{scenes,pairs}-heldout.shard (synthetic_data.h):
//                          each record is validated (block checksum, finite values) and copied
//                          out of the memory map;
//   from scene .npz files  `eval` of any directory: file i is example i, read when its chunk is.
// Every error names the file and the record.
#pragma once

#include "storage/shard.h"
#include "storage/shard_loader.h"

#include <filesystem>
#include <memory>
#include <span>
#include <vector>

namespace up::phases {

class HeldoutExamples {
 public:
  static HeldoutExamples from_shard(const std::filesystem::path& shard);
  static HeldoutExamples from_scene_files(std::vector<std::filesystem::path> files);

  int64_t size() const;
  // (len(indices), floats per record) the examples `indices`, as records of the shard schema.
  storage::RecordBatch records(std::span<const int64_t> indices) const;

 private:
  std::shared_ptr<const storage::ShardReader> shard_;  // or
  std::vector<std::filesystem::path> scene_files_;
};

}  // namespace up::phases
