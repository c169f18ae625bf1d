// The training loader over packed shards: one rank's subset of the records, shuffled by
// (seed, epoch), assembled into batches by a prefetch thread.
//
// Sampling: the global order is a permutation of all records drawn from Rng(seed, epoch) — the
// same on every rank — truncated to a multiple of world_size; rank r takes positions
// r, r + world_size, ... so ranks see disjoint records and the same number of batches.
// Bad records (checksum mismatch, NaN/Inf) throw, naming file and record, unless
// skip_bad_records is set: then they are skipped and counted in bad_records().
#pragma once

#include "storage/shard.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

namespace up::storage {

struct LoaderConfig {
  int64_t batch_size = 32;
  uint64_t seed = 0;
  int rank = 0;
  int world_size = 1;
  bool shuffle = true;
  bool drop_last = true;  // a short final batch is dropped (ranks stay in step)
  bool skip_bad_records = false;
  int prefetch_batches = 4;  // batches assembled ahead of the consumer
};

struct RecordBatch {
  Tensor records;                // (B, floats_per_record)
  std::vector<int64_t> indices;  // (B,) global record indices across the shard list
};

class ShardLoader {
 public:
  ShardLoader(const std::vector<std::filesystem::path>& shards, LoaderConfig config);
  ~ShardLoader();
  ShardLoader(const ShardLoader&) = delete;
  ShardLoader& operator=(const ShardLoader&) = delete;

  ShardKind kind() const { return kind_; }
  int64_t total_records() const { return total_; }
  int64_t rank_records() const;  // this rank's records per epoch (before bad-record skipping)

  // Starts `epoch` at its batch `first_batch` (a resume mid-epoch) without reading the batches
  // before it; first_batch > 0 needs skip_bad_records off, since skipped records shift batches.
  void start_epoch(int epoch, int64_t first_batch = 0);
  bool next(RecordBatch& batch);  // false at the end of the epoch; rethrows a producer error
  int64_t bad_records() const { return bad_records_.load(); }

 private:
  void produce(std::vector<int64_t> order);
  void stop();
  std::span<const float> record(int64_t global, bool& bad);

  LoaderConfig config_;
  std::vector<std::unique_ptr<ShardReader>> readers_;
  std::vector<int64_t> offsets_;  // offsets_[k] = first global index of shard k
  ShardKind kind_ = ShardKind::kPair;
  int64_t total_ = 0;
  std::atomic<int64_t> bad_records_{0};

  std::thread producer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<RecordBatch> ready_;
  bool producer_done_ = true;
  bool stopping_ = false;
  std::exception_ptr error_;
};

// Typed views of a record batch.
SceneBatch scene_batch_from_records(const RecordBatch& batch);
PairBatch pair_batch_from_records(const RecordBatch& batch);

}  // namespace up::storage
