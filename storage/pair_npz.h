// Trajectory pairs as one .npz, so Python tools can produce and inspect them:
//   history (N, 20, 5) float32   future (N, 80, 3) float32   source (N,) int32 PairSource code
// (0 unknown, 1 nuplan, 2 waymo, 3 lyft). Reading accepts any numeric dtype for the tensors and
// any integer dtype for source, and rejects NaN/Inf, wrong shapes and unknown source codes with an
// error naming the file, the key and the record.
#pragma once

#include "core/data/pair_batch.h"
#include "storage/npz.h"

#include <filesystem>
#include <span>
#include <vector>

namespace up::storage {

NpzArchive pairs_to_npz(std::span<const TrajectoryPair> pairs);
std::vector<TrajectoryPair> pairs_from_npz(const NpzArchive& archive);

std::vector<TrajectoryPair> read_pairs_npz(const std::filesystem::path& path);
void write_pairs_npz(const std::filesystem::path& path, std::span<const TrajectoryPair> pairs,
                     ZipCompression compression = ZipCompression::kStored);

}  // namespace up::storage
