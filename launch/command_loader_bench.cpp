// `uniplanner loader-bench SHARDS...`: how fast the shard loader delivers typed training batches
// (SceneBatch or PairBatch), with its prefetch thread, for comparison with a training step's rate
// (tests/bench/loader_vs_training.sh). The last line is samples_per_s=<number>.
#include "launch/command_registry.h"
#include "storage/data_files.h"
#include "storage/shard_loader.h"

#include <chrono>
#include <ctime>
#include <iostream>

namespace up::launch {
namespace {

struct LoaderBenchOptions {
  std::vector<std::string> shards;
  int64_t batch = 32;
  int epochs = 2;
};

int run_loader_bench(const LoaderBenchOptions& o) {
  storage::LoaderConfig config;
  config.batch_size = o.batch;
  storage::ShardLoader loader(storage::expand_data_files(o.shards, ".shard"), config);
  int64_t samples = 0;
  double checksum = 0;  // consumes the batches so nothing is optimised away
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();  // all threads: consumer + prefetch
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    loader.start_epoch(epoch);
    storage::RecordBatch batch;
    while (loader.next(batch)) {
      if (loader.kind() == storage::ShardKind::kScene)
        checksum += storage::scene_batch_from_records(batch).ego_agent_future[0];
      else checksum += storage::pair_batch_from_records(batch).history[0];
      samples += static_cast<int64_t>(batch.indices.size());
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::cout << "loader: " << samples << (loader.kind() == storage::ShardKind::kScene ? " scenes" : " pairs") << " in "
            << seconds << " s wall, " << cpu_seconds << " s CPU (batch " << o.batch << ", checksum " << checksum
            << ")\n"
            << "cpu_samples_per_s=" << samples / cpu_seconds << "\nsamples_per_s=" << samples / seconds << "\n";
  return 0;
}

CommandRegistrar registrar("loader-bench", "Shard loader throughput in samples/s (typed batches, prefetch thread)",
                           [](CLI::App& app) {
                             auto o = std::make_shared<LoaderBenchOptions>();
                             app.add_option("shards", o->shards, ".shard files or directories")->required();
                             app.add_option("--batch", o->batch, "batch size")->check(CLI::PositiveNumber);
                             app.add_option("--epochs", o->epochs, "passes over the data")->check(CLI::PositiveNumber);
                             return CommandRunner([o] { return run_loader_bench(*o); });
                           });

}  // namespace
}  // namespace up::launch
