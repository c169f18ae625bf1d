// `uniplanner pack`: turns .npz files (scene or pair files, or directories of them) or freshly
// generated synthetic data into packed shards: DIR/scenes-<k>.shard and DIR/pairs-<k>.shard.
#include "core/world/synthetic_dataset.h"
#include "launch/command_registry.h"
#include "storage/data_files.h"
#include "storage/pair_npz.h"
#include "storage/scene_npz.h"
#include "storage/shard.h"

#include <cstdio>
#include <iostream>

namespace up::launch {
namespace {

struct PackOptions {
  std::vector<std::string> inputs;
  std::string out;
  std::string generate_style;
  int64_t count = 0;
  uint64_t seed = 0;
  int64_t records_per_shard = 100000;
};

// Rolls over to a new shard file every records_per_shard records.
class ShardSequence {
 public:
  ShardSequence(std::filesystem::path dir, std::string prefix, storage::ShardKind kind, int64_t per_shard)
      : dir_(std::move(dir)), prefix_(std::move(prefix)), kind_(kind), per_shard_(per_shard) {}
  template <typename Record>
  void append(const Record& r) {
    if (!writer_ || in_shard_ == per_shard_) roll();
    writer_->append(r);
    ++in_shard_;
    ++total_;
  }
  int64_t finish() {
    if (writer_) writer_->finish();
    return total_;
  }

 private:
  void roll() {
    if (writer_) writer_->finish();
    char name[64];
    std::snprintf(name, sizeof name, "%s-%05d.shard", prefix_.c_str(), files_++);
    writer_ = std::make_unique<storage::ShardWriter>(dir_ / name, kind_);
    in_shard_ = 0;
  }
  std::filesystem::path dir_;
  std::string prefix_;
  storage::ShardKind kind_;
  int64_t per_shard_;
  std::unique_ptr<storage::ShardWriter> writer_;
  int64_t in_shard_ = 0, total_ = 0;
  int files_ = 0;
};

int run_pack(const PackOptions& o) {
  std::filesystem::create_directories(o.out);
  ShardSequence scenes(o.out, "scenes", storage::ShardKind::kScene, o.records_per_shard);
  ShardSequence pairs(o.out, "pairs", storage::ShardKind::kPair, o.records_per_shard);
  if (!o.generate_style.empty()) {
    const auto style = world::dataset_style_from_name(o.generate_style);
    if (style == world::DatasetStyle::kNuplan) {
      for (int64_t i = 0; i < o.count; ++i)
        scenes.append(world::generate_scene(style, o.seed, static_cast<uint64_t>(i)));
    } else {
      int64_t n = 0;
      for (uint64_t w = 0; n < o.count; ++w)
        for (const TrajectoryPair& p : world::generate_pairs(style, o.seed, w))
          if (n++ < o.count) pairs.append(p);
    }
  }
  if (!o.inputs.empty())
    for (const auto& file : storage::expand_data_files(o.inputs, ".npz")) {
      const storage::NpzArchive archive = storage::read_npz(file);
      if (archive.contains("history")) {
        for (const TrajectoryPair& p : storage::pairs_from_npz(archive)) pairs.append(p);
      } else {
        scenes.append(storage::scene_from_npz(archive));
      }
    }
  const int64_t n_scenes = scenes.finish(), n_pairs = pairs.finish();
  std::cout << "pack: " << n_scenes << " scenes, " << n_pairs << " pairs -> " << o.out << "\n";
  return 0;
}

CommandRegistrar registrar("pack", "Pack .npz scenes/pairs or generated data into training shards", [](CLI::App& app) {
  auto o = std::make_shared<PackOptions>();
  app.add_option("data", o->inputs, ".npz files or directories of them");
  app.add_option("--out", o->out, "output directory")->required();
  app.add_option("--generate", o->generate_style,
                 "pack freshly generated data of this style instead of / besides files")
      ->check(CLI::IsMember({"nuplan", "waymo", "lyft"}));
  app.add_option("--count", o->count, "records to generate (with --generate)");
  app.add_option("--seed", o->seed, "generation seed (with --generate)");
  app.add_option("--records-per-shard", o->records_per_shard, "records per shard file")->check(CLI::PositiveNumber);
  return CommandRunner([o] {
    if (o->inputs.empty() && o->generate_style.empty())
      throw std::invalid_argument("pack: give .npz inputs or --generate STYLE");
    return run_pack(*o);
  });
});

}  // namespace
}  // namespace up::launch
