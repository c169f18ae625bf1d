#include "phases/heldout_examples.h"

#include "storage/scene_npz.h"

#include <cstring>

namespace up::phases {

HeldoutExamples HeldoutExamples::from_shard(const std::filesystem::path& shard) {
  HeldoutExamples examples;
  examples.shard_ = std::make_shared<const storage::ShardReader>(shard);
  return examples;
}

HeldoutExamples HeldoutExamples::from_scene_files(std::vector<std::filesystem::path> files) {
  HeldoutExamples examples;
  examples.scene_files_ = std::move(files);
  return examples;
}

int64_t HeldoutExamples::size() const { return shard_ ? shard_->size() : static_cast<int64_t>(scene_files_.size()); }

storage::RecordBatch HeldoutExamples::records(std::span<const int64_t> indices) const {
  const int64_t floats = shard_ ? shard_->record_floats() : storage::shard_record_floats(storage::ShardKind::kScene);
  storage::RecordBatch batch{Tensor::uninitialized({static_cast<int64_t>(indices.size()), floats}),
                             {indices.begin(), indices.end()}};
  for (size_t k = 0; k < indices.size(); ++k) {
    const std::span<float> record(batch.records.data() + static_cast<int64_t>(k) * floats, static_cast<size_t>(floats));
    if (shard_) {
      shard_->validate_record(indices[k]);
      const std::span<const float> stored = shard_->record(indices[k]);
      std::memcpy(record.data(), stored.data(), stored.size_bytes());
    } else {
      storage::scene_to_record(storage::read_scene_npz(scene_files_[static_cast<size_t>(indices[k])]), record);
    }
  }
  return batch;
}

}  // namespace up::phases
