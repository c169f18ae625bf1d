#include "phases/dictionary_build_shards.h"

#include "dist/agreed_step.h"
#include "phases/dictionary_build_clock.h"
#include "storage/shard.h"

#include <algorithm>
#include <memory>
#include <unordered_map>

namespace up {
namespace {

using dist::run_agreed;

constexpr int kHistoryValues = kHistorySteps * kHistoryFeatures;  // 100
constexpr int kFutureValues = kFutureSteps * kFutureFeatures;     // 240
constexpr size_t kFloatsPerCacheLine = 16;
constexpr int64_t kPrefetchAhead = 4;  // pairs

// All pair shards of the input as one sequence of records, memory-mapped.
class PairShards {
 public:
  explicit PairShards(const std::vector<std::string>& paths) : offsets_{0} {
    for (const std::string& path : paths) {
      readers_.push_back(std::make_unique<storage::ShardReader>(path));
      if (readers_.back()->kind() != storage::ShardKind::kPair)
        throw std::invalid_argument(path + ": not a pair shard (build-dict needs pair records)");
      offsets_.push_back(offsets_.back() + readers_.back()->size());
    }
  }
  int64_t size() const { return offsets_.back(); }
  // Every rank reads its own range, then its bins' pairs from all over the input: nearly every
  // page of every shard, so they are mapped up front (ShardReader::populate).
  void populate() const {
    for (const auto& reader : readers_) reader->populate();
  }
  // (341) history (100), future (240), source of pair `pair_index`; `check` also rejects NaN
  // pairs and bad source codes, naming the file and record.
  std::span<const float> record(int64_t pair_index, bool check = false) const {
    const auto shard = std::upper_bound(offsets_.begin(), offsets_.end(), pair_index) - offsets_.begin() - 1;
    const int64_t local = pair_index - offsets_[shard];
    if (check) readers_[shard]->validate_record(local);
    return readers_[shard]->record(local);
  }
  // Asks the CPU to bring the record of `pair_index` (already checked) into the cache.
  void prefetch(int64_t pair_index) const {
    const std::span<const float> record = this->record(pair_index);
    for (size_t line = 0; line < record.size(); line += kFloatsPerCacheLine) __builtin_prefetch(record.data() + line);
  }
  // After every rank checked its share of the records without error: each block holds a record
  // of some rank's share, and that rank checked the whole block.
  void mark_all_blocks_verified() const {
    for (const auto& reader : readers_) reader->mark_all_blocks_verified();
  }

 private:
  std::vector<std::unique_ptr<storage::ShardReader>> readers_;
  std::vector<int64_t> offsets_;  // (F + 1) first pair index of each shard
};

struct BinSize {
  BinKey key{};
  int64_t pairs = 0;
};

// Step 1: features and bin keys of pairs [begin, end), in pair-index order; adds their motion
// types to *motion.
std::vector<BinnedIndex> bin_range(const PairShards& shards, int64_t begin, int64_t end,
                                   const DictionaryBuildConfig& config, SourceMotionStatistics* motion) {
  std::vector<BinnedIndex> binned;
  binned.reserve((end - begin) * 5 / 4);  // headroom (untouched) for receiving a bit more in the exchange
  binned.resize(end - begin);
  for (int64_t i = begin; i < end; ++i) {
    const std::span<const float> record = shards.record(i, /*check=*/true);
    binned[i - begin] = {compute_bin_key(compute_motion_features(record.data(), config.features), config.resolution),
                         i};
    const float* history = record.data();
    const float* future = history + kHistoryValues;
    (*motion)[static_cast<int>(future[kFutureValues])].add(history, future, config.motion);  // source code checked
  }
  return binned;
}

struct BinKeyHasher {
  size_t operator()(const BinKey& key) const { return bin_key_hash(key); }
};
struct SameBin {
  bool operator()(const BinKey& a, const BinKey& b) const { return same_bin(a, b); }
};
template <typename Value>
using BinMap = std::unordered_map<BinKey, Value, BinKeyHasher, SameBin>;  // ~10^4 bins: cache-resident

// Sizes of the bins of `binned` (any order), in no particular order: counted by key, so the
// records need no sort before the exchange.
std::vector<BinSize> bin_sizes(const std::vector<BinnedIndex>& binned) {
  BinMap<int64_t> counts;
  for (const BinnedIndex& b : binned) ++counts[b.key];
  std::vector<BinSize> sizes;
  for (const auto& [key, pairs] : counts) sizes.push_back({key, pairs});
  return sizes;
}

// The position of each key of `bins` in that list.
BinMap<uint64_t> bin_positions(const std::vector<BinSize>& bins) {
  BinMap<uint64_t> position_of;
  for (size_t bin = 0; bin < bins.size(); ++bin) position_of[bins[bin].key] = bin;
  return position_of;
}

// Sorts `records` into (bin key, pair index) order; `bins` holds every key among them, in key order,
// and `position_of` their positions there (bin_positions). Each record is packed into one word, bin position · 2^40 + pair index, and the words are sorted:
// far faster than sorting the 32-byte records by a five-field comparison. Inputs too large to
// pack (2^24 bins or 2^40 pairs) take the comparison sort.
void sort_by_bin(std::vector<BinnedIndex>& records, const std::vector<BinSize>& bins,
                 const BinMap<uint64_t>& position_of) {
  constexpr int kIndexBits = 40;
  constexpr uint64_t kIndexMask = (uint64_t{1} << kIndexBits) - 1;
  bool packable = bins.size() < (uint64_t{1} << (64 - kIndexBits));
  for (const BinnedIndex& r : records) packable &= static_cast<uint64_t>(r.pair_index) <= kIndexMask;
  if (!packable) {
    std::sort(records.begin(), records.end(),
              [](const BinnedIndex& a, const BinnedIndex& b) { return bin_then_index_less(a, b); });
    return;
  }
  std::vector<uint64_t> words(records.size());  // (N) bin position · 2^40 + pair index
  for (size_t i = 0; i < records.size(); ++i)
    words[i] = position_of.find(records[i].key)->second << kIndexBits | static_cast<uint64_t>(records[i].pair_index);
  std::sort(words.begin(), words.end());
  for (size_t i = 0; i < records.size(); ++i)
    records[i] = {bins[words[i] >> kIndexBits].key, static_cast<int64_t>(words[i] & kIndexMask)};
}

// Step 2: the owning rank of each bin of `bins` (key order, summed over ranks), largest bin first
// to the least-loaded rank (longest-processing-time scheduling; deterministic ties).
std::vector<int> assign_bins(const std::vector<BinSize>& bins, int ranks) {
  std::vector<size_t> order(bins.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bins[a].pairs > bins[b].pairs; });
  std::vector<int64_t> load(ranks, 0);
  std::vector<int> owner(bins.size());
  for (size_t bin : order) {
    const int rank = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[bin] = rank;
    load[rank] += bins[bin].pairs;
  }
  return owner;
}

// Bins of all ranks, merged by key and in key order, from every rank's local sizes.
std::vector<BinSize> global_bin_sizes(const dist::Communicator& comm, const std::vector<BinnedIndex>& binned) {
  std::vector<BinSize> all = comm.allgatherv(std::span<const BinSize>(bin_sizes(binned)));
  std::sort(all.begin(), all.end(), [](const BinSize& a, const BinSize& b) { return bin_key_less(a.key, b.key); });
  std::vector<BinSize> merged;
  for (const BinSize& b : all) {
    if (merged.empty() || !same_bin(merged.back().key, b.key)) merged.push_back({b.key, 0});
    merged.back().pairs += b.pairs;
  }
  return merged;
}

// Steps 2-3: from this rank's records in pair-index order, returns the (bin key, pair index)
// records of the bins this rank owns, sorted, in the memory of `binned`.
std::vector<BinnedIndex> exchange_bins(const dist::Communicator& comm, std::vector<BinnedIndex> binned) {
  const std::vector<BinSize> bins = global_bin_sizes(comm, binned);
  const BinMap<uint64_t> position_of = bin_positions(bins);
  if (comm.size() == 1) {
    sort_by_bin(binned, bins, position_of);
    return binned;
  }
  const std::vector<int> owner = assign_bins(bins, comm.size());
  std::vector<int> record_owner(binned.size()), counts(comm.size(), 0);  // (N), (R)
  for (size_t i = 0; i < binned.size(); ++i) ++counts[record_owner[i] = owner[position_of.find(binned[i].key)->second]];
  std::vector<int> next(comm.size());  // (R) where the next record for each rank goes in `send`
  std::exclusive_scan(counts.begin(), counts.end(), next.begin(), 0);
  std::vector<BinnedIndex> send(binned.size());  // grouped by destination
  for (size_t i = 0; i < binned.size(); ++i) send[next[record_owner[i]]++] = binned[i];
  std::vector<BinnedIndex>& mine = binned;  // received into the memory of the records sent
  comm.alltoallv(std::span<const BinnedIndex>(send), std::span<const int>(counts), &mine);
  sort_by_bin(mine, bins, position_of);
  return std::move(mine);
}

}  // namespace

std::optional<TrajectoryDictionary> build_dictionary_from_shards(const dist::Communicator& comm,
                                                                 const std::vector<std::string>& shard_files,
                                                                 const DictionaryBuildConfig& config,
                                                                 DictionaryBuildTimings* timings) {
  DictionaryBuildTimings local;
  dictionary_build::StageClock clock;
  std::unique_ptr<PairShards> shards;
  run_agreed(comm, "opening pair shards", [&] { shards = std::make_unique<PairShards>(shard_files); });
  shards->populate();
  const int64_t n = shards->size();
  if (n == 0) throw std::invalid_argument("build-dict: no pairs in the input");
  clock.lap(local.load);

  const int64_t begin = n * comm.rank() / comm.size(), end = n * (comm.rank() + 1) / comm.size();
  std::vector<BinnedIndex> binned;
  SourceMotionStatistics share_motion;
  add_input_motion(share_motion, {}, config.motion);  // names the sources
  run_agreed(comm, "binning pairs", [&] { binned = bin_range(*shards, begin, end, config, &share_motion); });
  local.pairs_loaded = end - begin;
  std::vector<int64_t> motion_counts = flatten_motion_counts(share_motion);
  comm.allreduce(std::span<int64_t>(motion_counts), dist::ReduceOp::kSum);
  shards->mark_all_blocks_verified();  // run_agreed: every rank's share passed
  clock.lap(local.bin);

  const std::vector<BinnedIndex> mine = exchange_bins(comm, std::move(binned));
  local.pairs_clustered = static_cast<int64_t>(mine.size());
  clock.lap(local.exchange);

  const BinPairReader read = [&](int64_t position, float* history, float* future) {
    // A bin's pairs lie all over the input: fetch a later one's record while this one is copied.
    if (position + kPrefetchAhead < static_cast<int64_t>(mine.size()))
      shards->prefetch(mine[position + kPrefetchAhead].pair_index);
    const float* record = shards->record(mine[position].pair_index).data();
    std::copy_n(record, kHistoryValues, history);
    std::copy_n(record + kHistoryValues, kFutureValues, future);
  };
  int64_t bins = 0;
  std::vector<BinnedIndex> kept;
  for (int64_t position : cluster_sorted_bins(mine, read, config, &bins)) kept.push_back(mine[position]);
  bins = comm.allreduce(bins, dist::ReduceOp::kSum);
  clock.lap(local.cluster);

  const std::vector<BinnedIndex> all_kept = comm.gatherv(std::span<const BinnedIndex>(kept), /*root=*/0);
  std::optional<TrajectoryDictionary> dictionary;
  if (comm.is_root()) {
    std::vector<BinnedPair> entries(all_kept.size());
    for (size_t i = 0; i < all_kept.size(); ++i) {
      entries[i].pair = storage::record_to_pair(shards->record(all_kept[i].pair_index));
      entries[i].pair_index = all_kept[i].pair_index;
      bin_pair(entries[i], config);
    }
    dictionary = assemble_dictionary(std::move(entries), n, bins, unflatten_motion_counts(motion_counts), config);
  }
  clock.lap(local.gather);
  local.total = clock.total();
  if (timings) *timings = local;
  return dictionary;
}

}  // namespace up
