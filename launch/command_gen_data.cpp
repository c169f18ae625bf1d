// `uniplanner gen-data`: writes a synthetic dataset (core/world/). nuplan style writes one
// GameFormer .npz per scene ({map_name}_{token}.npz); waymo and lyft styles write trajectory
// pairs as pairs_<style>_<k>.npz files of at most --pairs-per-file pairs each.
#include "core/world/synthetic_dataset.h"
#include "launch/command_registry.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

namespace up::launch {
namespace {

struct GenDataOptions {
  std::string style = "nuplan";
  int64_t count = 100;
  uint64_t seed = 0;
  std::string out;
  bool compressed = false;
  int64_t pairs_per_file = 100000;
};

int write_scenes(const GenDataOptions& o, world::DatasetStyle style, storage::ZipCompression compression) {
  for (int64_t i = 0; i < o.count; ++i) {
    const Scene scene = world::generate_scene(style, o.seed, static_cast<uint64_t>(i));
    storage::write_scene_npz(std::filesystem::path(o.out) / (scene.map_name + "_" + scene.token + ".npz"), scene,
                             compression);
  }
  return 0;
}

int write_pairs(const GenDataOptions& o, world::DatasetStyle style, storage::ZipCompression compression) {
  std::vector<TrajectoryPair> buffer;
  int64_t written = 0;
  int file = 0;
  auto flush = [&](size_t n) {
    char name[64];
    std::snprintf(name, sizeof name, "pairs_%s_%05d.npz", o.style.c_str(), file++);
    storage::write_pairs_npz(std::filesystem::path(o.out) / name, std::span(buffer.data(), n), compression);
    buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
    written += static_cast<int64_t>(n);
  };
  for (uint64_t world_index = 0; written + static_cast<int64_t>(buffer.size()) < o.count; ++world_index) {
    const auto pairs = world::generate_pairs(style, o.seed, world_index);
    buffer.insert(buffer.end(), pairs.begin(), pairs.end());
    while (static_cast<int64_t>(buffer.size()) >= o.pairs_per_file && written < o.count)
      flush(static_cast<size_t>(std::min<int64_t>(o.pairs_per_file, o.count - written)));
  }
  if (written < o.count) flush(static_cast<size_t>(o.count - written));
  return 0;
}

CommandRegistrar registrar(
    "gen-data", "Generate a synthetic dataset (nuplan scenes or waymo/lyft pairs)", [](CLI::App& app) {
      auto o = std::make_shared<GenDataOptions>();
      app.add_option("--style", o->style, "nuplan (scenes), waymo or lyft (trajectory pairs)")
          ->check(CLI::IsMember({"nuplan", "waymo", "lyft"}));
      app.add_option("--count", o->count, "number of scenes (nuplan) or pairs (waymo, lyft)")
          ->check(CLI::PositiveNumber);
      app.add_option("--seed", o->seed, "dataset seed: same seed, same bytes");
      app.add_option("--out", o->out, "output directory (created)")->required();
      app.add_flag("--compressed", o->compressed, "deflate members (np.savez_compressed) instead of storing them");
      app.add_option("--pairs-per-file", o->pairs_per_file, "pairs per .npz file")->check(CLI::PositiveNumber);
      return CommandRunner([o] {
        std::filesystem::create_directories(o->out);
        const auto style = world::dataset_style_from_name(o->style);
        const auto compression = o->compressed ? storage::ZipCompression::kDeflated : storage::ZipCompression::kStored;
        const auto start = std::chrono::steady_clock::now();
        const std::clock_t cpu_start = std::clock();
        const int rc = style == world::DatasetStyle::kNuplan ? write_scenes(*o, style, compression)
                                                             : write_pairs(*o, style, compression);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
        // CPU time is the per-core figure on a shared machine; wall time includes waiting for a core.
        std::cout << "gen-data: " << o->count << (style == world::DatasetStyle::kNuplan ? " scenes" : " pairs") << " ("
                  << o->style << ", seed " << o->seed << ") in " << seconds << " s wall, " << cpu_seconds
                  << " s CPU = " << o->count / cpu_seconds << " per CPU-second -> " << o->out << "\n";
        return rc;
      });
    });

}  // namespace
}  // namespace up::launch
