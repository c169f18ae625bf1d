// The batches a phase trains on, epoch by epoch, for either kind of PhaseModel (phase_model.h):
//
//   shards    a ShardLoader (storage/shard_loader.h) over model.train_shards(): this rank's
//             share of a permutation drawn from Rng(seed, epoch), full batches only, assembled
//             by the loader's prefetch thread; every rank gets floor(N / W) / B batches
//   in memory a dist::DistributedSampler over [0, model.train_size()) with the same seed and
//             drop_last: indices r, r + W, ... of the epoch's permutation
//
// A position in the stream is (epoch, batch): what the phase runner checkpoints. start_epoch
// draws and drops the batches before the position, so a resumed epoch continues with the very
// batches the interrupted run would have trained on.
#pragma once

#include "dist/distributed_sampler.h"
#include "phases/phase_model.h"
#include "storage/shard_loader.h"

#include <memory>
#include <optional>
#include <vector>

namespace up::phases {

class TrainingBatches {
 public:
  // batch_size: the global batch, split evenly over world_size ranks. Throws when it does not
  // divide over the ranks or exceeds the training examples.
  TrainingBatches(PhaseModel& model, int64_t batch_size, uint64_t seed, int rank, int world_size);

  int64_t local_batch() const { return local_batch_; }          // examples per rank per step
  int64_t steps_per_epoch() const { return steps_per_epoch_; }  // the same on every rank

  // Positions the stream at batch `position` of `epoch`.
  void start_epoch(int64_t epoch, int64_t position);
  // Forward + backward of the model on the next batch of the epoch; returns its mean loss.
  double train_next(uint64_t step_seed);

 private:
  PhaseModel& model_;
  int64_t local_batch_ = 0;
  int64_t steps_per_epoch_ = 0;
  int64_t position_ = 0;                             // batches of the current epoch drawn
  std::unique_ptr<storage::ShardLoader> loader_;     // shard-backed models
  std::optional<dist::DistributedSampler> sampler_;  // in-memory models
  std::vector<int64_t> epoch_indices_;               // (samples per rank) the sampler's epoch
  storage::RecordBatch records_;                     // (local_batch, floats per record)
};

}  // namespace up::phases
