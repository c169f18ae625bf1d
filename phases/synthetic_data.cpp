#include "phases/synthetic_data.h"

#include "core/world/synthetic_dataset.h"
#include "storage/atomic_file.h"
#include "storage/file_bytes.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"
#include "storage/shard.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

namespace up::phases {
namespace fs = std::filesystem;
namespace {

std::string data_description(const RunConfig& config) {
  return "seed=" + std::to_string(config.seed) + "\n" + canonical_config_text(config, {"data"});
}

std::vector<fs::path> npz_files(const fs::path& directory) {
  std::vector<fs::path> files;
  if (fs::is_directory(directory))
    for (const auto& entry : fs::directory_iterator(directory))
      if (entry.path().extension() == ".npz") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void write_scenes(const fs::path& directory, uint64_t seed, int64_t first, int64_t count) {
  fs::create_directories(directory);
  for (int64_t i = first; i < first + count; ++i) {
    const Scene scene = world::generate_scene(world::DatasetStyle::kNuplan, seed, static_cast<uint64_t>(i));
    char name[32];
    std::snprintf(name, sizeof(name), "scene_%06lld.npz", static_cast<long long>(i));
    storage::write_scene_npz(directory / name, scene);
  }
}

// What a training shard was packed from: one "name size mtime" line per source .npz file.
std::string source_manifest(const std::vector<fs::path>& files) {
  std::string text;
  for (const fs::path& file : files)
    text += file.filename().string() + " " + std::to_string(fs::file_size(file)) + " " +
            std::to_string(fs::last_write_time(file).time_since_epoch().count()) + "\n";
  return text;
}

// Packs the .npz files of `source` into `shard` unless the shard's manifest says it already
// holds exactly these files.
void pack_split(const fs::path& source, const fs::path& shard, storage::ShardKind kind) {
  const std::vector<fs::path> files = npz_files(source);
  if (files.empty()) throw std::runtime_error(source.string() + ": no .npz files to pack into " + shard.string());
  const fs::path manifest_path = fs::path(shard.string() + ".source");
  const std::string manifest = source_manifest(files);
  if (fs::exists(shard) && fs::exists(manifest_path) && storage::read_file_text(manifest_path) == manifest) return;
  spdlog::info("packing {} .npz files of {} into {}", files.size(), source.string(), shard.string());
  fs::create_directories(shard.parent_path());
  fs::remove(manifest_path);
  storage::ShardWriter writer(shard, kind);
  for (const fs::path& file : files) {
    if (kind == storage::ShardKind::kScene) {
      writer.append(storage::read_scene_npz(file));
    } else {
      for (const TrajectoryPair& pair : storage::read_pairs_npz(file)) writer.append(pair);
    }
  }
  writer.finish();
  storage::write_file_atomically(manifest_path.string(), manifest);
}

}  // namespace

void write_pairs(const std::string& directory_name, uint64_t seed, int64_t count) {
  const fs::path directory(directory_name);
  fs::create_directories(directory);
  std::vector<TrajectoryPair> pairs;
  for (uint64_t world_index = 0; static_cast<int64_t>(pairs.size()) < count; ++world_index) {
    const auto style = world_index % 2 == 0 ? world::DatasetStyle::kWaymo : world::DatasetStyle::kLyft;
    const std::vector<TrajectoryPair> more = world::generate_pairs(style, seed, world_index / 2);
    pairs.insert(pairs.end(), more.begin(), more.end());
    if (world_index > 100000) throw std::runtime_error("synthetic world yields no trajectory pairs");
  }
  pairs.resize(static_cast<size_t>(count));
  storage::write_pairs_npz(directory / "pairs_00000.npz", pairs);
}

std::string split_shard(const RunConfig& config, storage::ShardKind kind, const std::string& split) {
  const std::string examples = kind == storage::ShardKind::kScene ? "scenes" : "pairs";
  return (fs::path(config.data.dir) / "shards" / (examples + "-" + split + ".shard")).string();
}

void pack_data_shards(const RunConfig& config) {
  const fs::path root(config.data.dir);
  for (const std::string split : {"train", "heldout"}) {
    pack_split(root / "scenes" / split, split_shard(config, storage::ShardKind::kScene, split),
               storage::ShardKind::kScene);
    pack_split(root / "pairs" / split, split_shard(config, storage::ShardKind::kPair, split),
               storage::ShardKind::kPair);
  }
}

void prepare_synthetic_data(const RunConfig& config) {
  const fs::path root(config.data.dir);
  const fs::path marker = root / "SYNTHETIC";
  const bool has_data = !npz_files(root / "scenes" / "train").empty() && !npz_files(root / "pairs" / "train").empty();
  if (has_data && !fs::exists(marker)) return;  // prepared (real) data: used as it is
  if (has_data) {
    if (storage::read_file_text(marker) == data_description(config)) return;
    spdlog::info("synthetic data in {} was made for other data.* values: regenerating", config.data.dir);
  }
  if (!config.data.generate_when_absent)
    throw std::runtime_error(config.data.dir +
                             ": no scenes/train and pairs/train .npz files, and "
                             "data.generate_when_absent is false (make them with `uniplanner gen-data`, `import` or "
                             "`gen-closed-loop-data`: docs/data.md)");
  spdlog::info("generating synthetic data in {}: {} + {} scenes, {} + {} pairs", config.data.dir,
               config.data.train_scenes, config.data.heldout_scenes, config.data.pairs, config.data.heldout_pairs);
  fs::remove_all(root / "scenes");
  fs::remove_all(root / "pairs");
  fs::remove_all(root / "shards");
  fs::remove(marker);
  write_scenes(root / "scenes" / "train", config.seed, 0, config.data.train_scenes);
  write_scenes(root / "scenes" / "heldout", config.seed, config.data.train_scenes, config.data.heldout_scenes);
  write_pairs(root / "pairs" / "train", config.seed, config.data.pairs);
  write_pairs(root / "pairs" / "heldout", config.seed + 1, config.data.heldout_pairs);
  storage::write_file_atomically(marker.string(), data_description(config));
}

std::vector<Scene> read_scenes(const RunConfig& config, const std::string& split) {
  std::vector<Scene> scenes;
  for (const fs::path& file : scene_files((fs::path(config.data.dir) / "scenes" / split).string()))
    scenes.push_back(storage::read_scene_npz(file));
  return scenes;
}

std::vector<fs::path> scene_files(const std::string& directory, int rank, int world_size) {
  const std::vector<fs::path> files = npz_files(directory);
  if (files.empty()) throw std::runtime_error(directory + ": no scene .npz files");
  std::vector<fs::path> mine;
  for (size_t i = static_cast<size_t>(rank); i < files.size(); i += static_cast<size_t>(world_size))
    mine.push_back(files[i]);
  return mine;
}

std::vector<TrajectoryPair> read_pairs(const RunConfig& config, const std::string& split) {
  const fs::path directory = fs::path(config.data.dir) / "pairs" / split;
  std::vector<TrajectoryPair> pairs;
  for (const fs::path& file : npz_files(directory)) {
    const std::vector<TrajectoryPair> more = storage::read_pairs_npz(file);
    pairs.insert(pairs.end(), more.begin(), more.end());
  }
  if (pairs.empty()) throw std::runtime_error(directory.string() + ": no trajectory pair .npz files");
  return pairs;
}

}  // namespace up::phases
