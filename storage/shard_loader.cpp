#include "storage/shard_loader.h"

#include "core/tensor/random.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace up::storage {

ShardLoader::ShardLoader(const std::vector<std::filesystem::path>& shards, LoaderConfig config) : config_(config) {
  if (shards.empty()) throw std::invalid_argument("ShardLoader: no shard files");
  if (config.batch_size <= 0) throw std::invalid_argument("ShardLoader: batch_size must be positive");
  if (config.world_size <= 0 || config.rank < 0 || config.rank >= config.world_size)
    throw std::invalid_argument("ShardLoader: rank " + std::to_string(config.rank) + " outside world size " +
                                std::to_string(config.world_size));
  for (const auto& path : shards) {
    readers_.push_back(std::make_unique<ShardReader>(path));
    if (readers_.back()->kind() != readers_.front()->kind())
      throw std::invalid_argument(path.string() + ": schema kind differs from " + readers_.front()->name());
    offsets_.push_back(total_);
    total_ += readers_.back()->size();
  }
  kind_ = readers_.front()->kind();
}

ShardLoader::~ShardLoader() { stop(); }

int64_t ShardLoader::rank_records() const { return total_ / config_.world_size; }

void ShardLoader::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (producer_.joinable()) producer_.join();
  ready_.clear();
  stopping_ = false;
}

void ShardLoader::start_epoch(int epoch, int64_t first_batch) {
  if (first_batch < 0 || (first_batch > 0 && config_.skip_bad_records))
    throw std::invalid_argument("shard loader: cannot start epoch " + std::to_string(epoch) + " at batch " +
                                std::to_string(first_batch) + (first_batch < 0 ? "" : " while skipping bad records"));
  stop();
  std::vector<int64_t> order(static_cast<size_t>(total_));
  std::iota(order.begin(), order.end(), 0);
  if (config_.shuffle) {  // Fisher–Yates from the epoch's own stream: identical on every rank
    Rng rng(config_.seed, static_cast<uint64_t>(epoch));
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  }
  order.resize(static_cast<size_t>(rank_records() * config_.world_size));
  std::vector<int64_t> mine;
  for (size_t i = static_cast<size_t>(config_.rank); i < order.size(); i += static_cast<size_t>(config_.world_size))
    mine.push_back(order[i]);
  mine.erase(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(std::min<size_t>(
                                              mine.size(), static_cast<size_t>(first_batch * config_.batch_size))));
  error_ = nullptr;
  producer_done_ = false;
  producer_ = std::thread(&ShardLoader::produce, this, std::move(mine));
}

std::span<const float> ShardLoader::record(int64_t global, bool& bad) {
  const size_t shard =
      static_cast<size_t>(std::upper_bound(offsets_.begin(), offsets_.end(), global) - offsets_.begin()) - 1;
  const ShardReader& reader = *readers_[shard];
  const int64_t local = global - offsets_[shard];
  try {
    reader.validate_record(local);  // also verifies the block checksum
    bad = false;
    return reader.record(local);
  } catch (const std::runtime_error&) {
    if (!config_.skip_bad_records) throw;
    bad = true;
    bad_records_.fetch_add(1);
    return {};
  }
}

void ShardLoader::produce(std::vector<int64_t> order) {
  try {
    const int64_t floats = readers_.front()->record_floats();
    size_t next = 0;
    while (next < order.size()) {
      RecordBatch batch{Tensor({config_.batch_size, floats}), {}};
      while (static_cast<int64_t>(batch.indices.size()) < config_.batch_size && next < order.size()) {
        bool bad = false;
        const std::span<const float> r = record(order[next], bad);
        if (!bad) {
          std::copy(r.begin(), r.end(), batch.records.data() + static_cast<int64_t>(batch.indices.size()) * floats);
          batch.indices.push_back(order[next]);
        }
        ++next;
      }
      const auto b = static_cast<int64_t>(batch.indices.size());
      if (b == 0 || (b < config_.batch_size && config_.drop_last)) break;
      if (b < config_.batch_size)
        batch.records =
            Tensor({b, floats}, std::vector<float>(batch.records.data(), batch.records.data() + b * floats));
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || static_cast<int>(ready_.size()) < config_.prefetch_batches; });
      if (stopping_) return;
      ready_.push_back(std::move(batch));
      changed_.notify_all();
    }
  } catch (...) {
    std::lock_guard lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard lock(mutex_);
  producer_done_ = true;
  changed_.notify_all();
}

bool ShardLoader::next(RecordBatch& batch) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || producer_done_; });
  if (ready_.empty()) {
    if (error_) std::rethrow_exception(error_);
    return false;
  }
  batch = std::move(ready_.front());
  ready_.pop_front();
  changed_.notify_all();
  return true;
}

SceneBatch scene_batch_from_records(const RecordBatch& batch) {
  const int64_t b = batch.records.dim(0);
  SceneBatch out = SceneBatch::zeros(b);
  const int64_t floats = batch.records.dim(1);
  for (int64_t i = 0; i < b; ++i)
    record_to_scene_batch({batch.records.data() + i * floats, static_cast<size_t>(floats)}, i, out);
  return out;
}

PairBatch pair_batch_from_records(const RecordBatch& batch) {
  const int64_t b = batch.records.dim(0);
  const int64_t floats = batch.records.dim(1);
  std::vector<TrajectoryPair> pairs;
  for (int64_t i = 0; i < b; ++i)
    pairs.push_back(record_to_pair({batch.records.data() + i * floats, static_cast<size_t>(floats)}));
  return stack_pairs(pairs);
}

}  // namespace up::storage
