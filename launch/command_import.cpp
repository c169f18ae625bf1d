// `uniplanner import --format waymo|lyft --in PATH... --out OUT`: trajectory pairs from real
// dataset files (docs/importers.md). Waymo inputs are scenario/ TFRecord files, Lyft inputs are
// .zarr directories. OUT ending in .shard is written as one pair shard (streamed), anything else
// as one pair .npz (keys history, future, source). Prints records, tracks, pairs and skips by reason.
#include "launch/command_registry.h"
#include "storage/importers/lyft_reader.h"
#include "storage/importers/recorded_pairs.h"
#include "storage/importers/waymo_reader.h"
#include "storage/pair_npz.h"
#include "storage/shard.h"

#include <iostream>
#include <memory>

namespace up::launch {
namespace {

struct ImportOptions {
  std::string format;
  std::vector<std::string> inputs;
  std::string out;
  storage::PairExtractionOptions extraction;
  bool compressed = false;
};

// Where pairs go: a shard takes them as they come; an .npz is written once at the end.
class PairSink {
 public:
  explicit PairSink(const ImportOptions& o) : o_(o) {
    if (std::filesystem::path(o.out).extension() == ".shard")
      shard_ = std::make_unique<storage::ShardWriter>(o.out, storage::ShardKind::kPair);
  }
  void take(std::vector<TrajectoryPair>& pairs) {
    if (!shard_) return;
    for (const TrajectoryPair& p : pairs) shard_->append(p);
    pairs.clear();
  }
  void finish(const std::vector<TrajectoryPair>& pairs) {
    if (shard_) return shard_->finish();
    storage::write_pairs_npz(o_.out, pairs,
                             o_.compressed ? storage::ZipCompression::kDeflated : storage::ZipCompression::kStored);
  }

 private:
  const ImportOptions& o_;
  std::unique_ptr<storage::ShardWriter> shard_;
};

int run_import(const ImportOptions& o) {
  const PairSource source = pair_source_from_name(o.format);
  PairSink sink(o);
  std::vector<TrajectoryPair> pairs;
  storage::PairCounts counts;
  int64_t records = 0;
  auto add_log = [&](const storage::RecordedLog& log) {
    extract_recorded_pairs(log, source, o.extraction, pairs, counts);
    sink.take(pairs);
  };
  for (const std::string& input : o.inputs) {
    if (source == PairSource::kWaymo)
      records += storage::read_waymo_file(input, [&](const storage::WaymoScenario& s) { add_log(s.log); });
    else records += storage::read_lyft_zarr(input, add_log);
  }
  sink.finish(pairs);
  std::cout << "import " << o.format << ": " << o.inputs.size() << " inputs, " << records
            << (source == PairSource::kWaymo ? " records (scenarios), " : " scenes, ") << counts.summary() << " -> "
            << o.out << "\n";
  return 0;
}

CommandRegistrar registrar(
    "import", "Trajectory pairs from Waymo Open Motion TFRecords or Lyft Level 5 zarrs", [](CLI::App& app) {
      auto o = std::make_shared<ImportOptions>();
      app.add_option("--format", o->format, "input dataset format")
          ->required()
          ->check(CLI::IsMember({"waymo", "lyft"}));
      app.add_option("--in", o->inputs, "Waymo scenario TFRecord files or Lyft .zarr directories")->required();
      app.add_option("--out", o->out, "pair .npz, or a pair shard if it ends in .shard")->required();
      app.add_option("--stride", o->extraction.stride, "steps between consecutive t0 of one track")
          ->check(CLI::PositiveNumber);
      app.add_option("--step-tolerance", o->extraction.step_tolerance_s, "allowed |step - 0.1 s| inside a window, s")
          ->check(CLI::NonNegativeNumber);
      app.add_flag("--compressed", o->compressed, "deflate the .npz members");
      return CommandRunner([o] { return run_import(*o); });
    });

}  // namespace
}  // namespace up::launch
