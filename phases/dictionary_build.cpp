#include "phases/dictionary_build.h"

#include "core/world/unicycle_pairs.h"
#include "dist/agreed_step.h"
#include "phases/dictionary_build_clock.h"
#include "phases/dictionary_build_shards.h"
#include "storage/pair_npz.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace up {
namespace {

using dist::run_agreed;

constexpr int64_t kExchangeRecordsPerRound = 1 << 17;  // ≈ 185 MB of BinnedPair per destination and round

// Step 1: this rank's share, with pair indices over the whole input.
std::vector<BinnedPair> load_share(const dist::Communicator& comm, const DictionaryBuildInputs& inputs,
                                   int64_t* total_pairs) {
  std::vector<BinnedPair> share;
  if (inputs.pair_files.empty()) {
    const SyntheticPairConfig synthetic{inputs.synthetic_pairs, inputs.synthetic_seed};
    const int64_t n = inputs.synthetic_pairs, begin = n * comm.rank() / comm.size(),
                  end = n * (comm.rank() + 1) / comm.size();
    share.resize(end - begin);
    for (int64_t i = begin; i < end; ++i) {
      share[i - begin].pair = generate_synthetic_pair(synthetic, i);
      share[i - begin].pair_index = i;
    }
    *total_pairs = n;
    return share;
  }
  const size_t files = inputs.pair_files.size();
  std::vector<int64_t> counts(files, 0);          // (F) pairs per file; filled by the reading rank
  std::vector<std::vector<TrajectoryPair>> mine;  // the files this rank read, in file order
  run_agreed(comm, "reading pair files", [&] {
    for (size_t f = comm.rank(); f < files; f += comm.size()) {
      mine.push_back(storage::read_pairs_npz(inputs.pair_files[f]));
      counts[f] = static_cast<int64_t>(mine.back().size());
    }
  });
  comm.allreduce(std::span<int64_t>(counts), dist::ReduceOp::kSum);
  std::vector<int64_t> offsets(files + 1, 0);  // (F + 1) first pair index of each file
  std::partial_sum(counts.begin(), counts.end(), offsets.begin() + 1);
  *total_pairs = offsets.back();
  int64_t mine_total = 0;
  for (const auto& file : mine) mine_total += static_cast<int64_t>(file.size());
  share.reserve(mine_total);
  size_t next = 0;
  for (size_t f = comm.rank(); f < files; f += comm.size(), ++next) {
    for (size_t i = 0; i < mine[next].size(); ++i)
      share.push_back({mine[next][i], offsets[f] + static_cast<int64_t>(i)});
    std::vector<TrajectoryPair>().swap(mine[next]);
  }
  return share;
}

// Step 3: after it, `pairs` holds exactly the pairs whose bins this rank owns.
void exchange_bins(const dist::Communicator& comm, std::vector<BinnedPair>& pairs) {
  const int ranks = comm.size();
  if (ranks == 1) return;
  auto owner = [&](const BinnedPair& p) {
    return static_cast<int>(bin_key_hash(p.key) % static_cast<uint64_t>(ranks));
  };
  std::vector<std::vector<BinnedPair>> outgoing(ranks);  // (R) pairs leaving for each rank
  size_t kept = 0;
  for (BinnedPair& p : pairs) {
    const int to = owner(p);
    if (to == comm.rank()) pairs[kept++] = p;
    else outgoing[to].push_back(p);
  }
  pairs.resize(kept);
  pairs.shrink_to_fit();
  int64_t largest = 0;
  for (const auto& out : outgoing) largest = std::max<int64_t>(largest, static_cast<int64_t>(out.size()));
  const int64_t rounds =
      (comm.allreduce(largest, dist::ReduceOp::kMax) + kExchangeRecordsPerRound - 1) / kExchangeRecordsPerRound;
  std::vector<int> send_counts(ranks);
  std::vector<BinnedPair> send, receive;
  for (int64_t round = 0; round < rounds; ++round) {
    send.clear();
    for (int r = 0; r < ranks; ++r) {
      const int64_t begin = std::min<int64_t>(round * kExchangeRecordsPerRound, outgoing[r].size());
      const int64_t end = std::min<int64_t>(begin + kExchangeRecordsPerRound, outgoing[r].size());
      send_counts[r] = static_cast<int>(end - begin);
      send.insert(send.end(), outgoing[r].begin() + begin, outgoing[r].begin() + end);
    }
    comm.alltoallv(std::span<const BinnedPair>(send), std::span<const int>(send_counts), &receive);
    pairs.insert(pairs.end(), receive.begin(), receive.end());
  }
}

// True when every input is a pair shard, false when none is; throws on a mix.
bool inputs_are_shards(const std::vector<std::string>& files) {
  const auto is_shard = [](const std::string& f) { return f.ends_with(".shard"); };
  const auto shards = std::count_if(files.begin(), files.end(), is_shard);
  if (shards != 0 && shards != static_cast<std::ptrdiff_t>(files.size()))
    throw std::invalid_argument("build-dict: give either pair shards (.shard) or pair .npz files, not both");
  return shards != 0;
}

}  // namespace

std::optional<TrajectoryDictionary> build_dictionary_across_ranks(const dist::Communicator& comm,
                                                                  const DictionaryBuildInputs& inputs,
                                                                  const DictionaryBuildConfig& config,
                                                                  DictionaryBuildTimings* timings) {
  if (!inputs.pair_files.empty() && inputs_are_shards(inputs.pair_files))
    return build_dictionary_from_shards(comm, inputs.pair_files, config, timings);
  DictionaryBuildTimings local;
  dictionary_build::StageClock clock;
  int64_t total_pairs = 0;
  std::vector<BinnedPair> pairs = load_share(comm, inputs, &total_pairs);
  local.pairs_loaded = static_cast<int64_t>(pairs.size());
  if (total_pairs == 0) throw std::invalid_argument("build-dict: no pairs in the input");
  clock.lap(local.load);
  run_agreed(comm, "binning pairs", [&] {
    for (BinnedPair& p : pairs) bin_pair(p, config);
  });
  SourceMotionStatistics share_motion;
  add_input_motion(share_motion, pairs, config.motion);
  std::vector<int64_t> motion_counts = flatten_motion_counts(share_motion);
  comm.allreduce(std::span<int64_t>(motion_counts), dist::ReduceOp::kSum);
  clock.lap(local.bin);
  exchange_bins(comm, pairs);
  local.pairs_clustered = static_cast<int64_t>(pairs.size());
  clock.lap(local.exchange);
  int64_t bins = 0;
  std::vector<BinnedPair> kept = cluster_bins(pairs, config, &bins);
  std::vector<BinnedPair>().swap(pairs);
  bins = comm.allreduce(bins, dist::ReduceOp::kSum);
  clock.lap(local.cluster);
  const std::vector<BinnedPair> all = comm.gatherv(std::span<const BinnedPair>(kept), /*root=*/0);
  std::optional<TrajectoryDictionary> dictionary;
  if (comm.is_root())
    dictionary = assemble_dictionary(all, total_pairs, bins, unflatten_motion_counts(motion_counts), config);
  clock.lap(local.gather);
  local.total = clock.total();
  if (timings) *timings = local;
  return dictionary;
}

}  // namespace up
