#include "storage/pair_npz.h"

#include <stdexcept>

namespace up::storage {

NpzArchive pairs_to_npz(std::span<const TrajectoryPair> pairs) {
  const PairBatch batch = stack_pairs(pairs);
  std::vector<int32_t> codes;
  for (PairSource s : batch.source) codes.push_back(static_cast<int32_t>(s));
  NpzArchive archive;
  archive.add("history", npy_from_tensor(batch.history));
  archive.add("future", npy_from_tensor(batch.future));
  archive.add("source", npy_from_int32(codes, {batch.size()}));
  return archive;
}

std::vector<TrajectoryPair> pairs_from_npz(const NpzArchive& archive) {
  PairBatch batch;
  batch.history = archive.tensor("history", {-1, kHistorySteps, kHistoryFeatures});
  const int64_t n = batch.history.dim(0);
  batch.future = archive.tensor("future", {n, kFutureSteps, kFutureFeatures});
  const std::vector<int64_t> codes = archive.integers("source", {n});
  for (size_t i = 0; i < codes.size(); ++i) {
    if (codes[i] < 0 || codes[i] > static_cast<int64_t>(PairSource::kLyft))
      throw std::runtime_error(archive.source() + ": source: record " + std::to_string(i) + ": unknown source code " +
                               std::to_string(codes[i]) + " (0 unknown, 1 nuplan, 2 waymo, 3 lyft)");
    batch.source.push_back(static_cast<PairSource>(codes[i]));
  }
  std::vector<TrajectoryPair> pairs;
  pairs.reserve(codes.size());
  for (int64_t i = 0; i < n; ++i) pairs.push_back(pair_from_batch(batch, i));
  return pairs;
}

std::vector<TrajectoryPair> read_pairs_npz(const std::filesystem::path& path) { return pairs_from_npz(read_npz(path)); }

void write_pairs_npz(const std::filesystem::path& path, std::span<const TrajectoryPair> pairs,
                     ZipCompression compression) {
  write_npz(path, pairs_to_npz(pairs), compression);
}

}  // namespace up::storage
