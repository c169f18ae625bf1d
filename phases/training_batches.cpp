#include "phases/training_batches.h"

#include <stdexcept>
#include <string>

namespace up::phases {
namespace {

// The per-rank share of the global batch; throws when it does not divide or fit.
int64_t local_batch_size(int64_t batch_size, int64_t examples, int world_size) {
  if (batch_size % world_size != 0)
    throw std::invalid_argument("batch size " + std::to_string(batch_size) + " is not a multiple of the " +
                                std::to_string(world_size) + " ranks");
  if (batch_size > examples)
    throw std::invalid_argument("batch size " + std::to_string(batch_size) + " is larger than the " +
                                std::to_string(examples) + " training examples");
  return batch_size / world_size;
}

}  // namespace

TrainingBatches::TrainingBatches(PhaseModel& model, int64_t batch_size, uint64_t seed, int rank, int world_size)
    : model_(model) {
  const std::vector<std::string> shards = model.train_shards();
  if (!shards.empty()) {
    const std::vector<std::filesystem::path> paths(shards.begin(), shards.end());
    int64_t examples = 0;
    for (const std::filesystem::path& path : paths) examples += storage::ShardReader(path).size();
    local_batch_ = local_batch_size(batch_size, examples, world_size);
    loader_ = std::make_unique<storage::ShardLoader>(paths, storage::LoaderConfig{.batch_size = local_batch_,
                                                                                  .seed = seed,
                                                                                  .rank = rank,
                                                                                  .world_size = world_size,
                                                                                  .shuffle = true,
                                                                                  .drop_last = true});
    steps_per_epoch_ = loader_->rank_records() / local_batch_;
  } else {
    local_batch_ = local_batch_size(batch_size, model.train_size(), world_size);
    sampler_.emplace(dist::DistributedSamplerConfig{.dataset_size = model.train_size(),
                                                    .world_size = world_size,
                                                    .rank = rank,
                                                    .seed = seed,
                                                    .shuffle = true,
                                                    .drop_last = true});
    steps_per_epoch_ = sampler_->samples_per_rank() / local_batch_;
  }
}

void TrainingBatches::start_epoch(int64_t epoch, int64_t position) {
  if (sampler_) {
    epoch_indices_ = sampler_->indices(epoch);
    position_ = position;
    return;
  }
  if (position > steps_per_epoch_)
    throw std::runtime_error("training shards: resume position " + std::to_string(position) + " is past epoch " +
                             std::to_string(epoch) + "'s " + std::to_string(steps_per_epoch_) + " batches");
  loader_->start_epoch(static_cast<int>(epoch), position);
  position_ = position;
}

double TrainingBatches::train_next(uint64_t step_seed) {
  if (position_ >= steps_per_epoch_) throw std::logic_error("TrainingBatches: the epoch has no batch left");
  ++position_;
  if (sampler_)
    return model_.train_batch(
        std::span<const int64_t>(epoch_indices_)
            .subspan(static_cast<size_t>((position_ - 1) * local_batch_), static_cast<size_t>(local_batch_)),
        step_seed);
  if (!loader_->next(records_))
    throw std::runtime_error("training shards: the loader ended the epoch after " + std::to_string(position_ - 1) +
                             " of " + std::to_string(steps_per_epoch_) + " batches");
  return model_.train_records(records_, step_seed);
}

}  // namespace up::phases
