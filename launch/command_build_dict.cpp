// `uniplanner build-dict`: the trajectory dictionary from auxiliary pairs, across MPI ranks.
//   mpirun -np R build/uniplanner build-dict --pairs DIR/pairs-*.shard --out dictionary.updict
//   mpirun -np R build/uniplanner build-dict --pairs a.npz b.npz ... --out dictionary.updict
//   build/uniplanner build-dict --synthetic-pairs 100000 --out dictionary.updict --report table1
#include "core/dictionary/dictionary_table.h"
#include "dist/agreed_step.h"
#include "launch/command_registry.h"
#include "phases/dictionary_build.h"
#include "storage/atomic_file.h"
#include "storage/dictionary_file.h"

#include <cstdio>
#include <ctime>
#include <memory>

namespace up::launch {
namespace {

struct BuildDictOptions {
  DictionaryBuildInputs inputs;
  DictionaryBuildConfig config;
  std::string out;
  std::string report;  // prefix of the Table 1 report files, empty for none
};

int run_build_dict(const BuildDictOptions& options) {
  if (options.inputs.pair_files.empty() == (options.inputs.synthetic_pairs == 0))
    throw std::invalid_argument("build-dict: give either --pairs or --synthetic-pairs");
  dist::Communicator comm;
  const std::clock_t cpu_start = std::clock();
  DictionaryBuildTimings timings;
  const std::optional<TrajectoryDictionary> dictionary =
      build_dictionary_across_ranks(comm, options.inputs, options.config, &timings);
  dist::run_on_root_agreed(comm, "writing the dictionary", [&] {
    storage::write_dictionary_file(options.out, *dictionary);
    if (!options.report.empty()) {
      storage::write_file_atomically(options.report + ".md", dictionary_table_markdown(*dictionary));
      storage::write_file_atomically(options.report + ".csv", dictionary_table_csv(*dictionary));
    }
    std::printf("ranks=%d pairs=%lld bins=%lld entries=%lld out=%s\n", comm.size(),
                static_cast<long long>(dictionary->input_pairs), static_cast<long long>(dictionary->bins),
                static_cast<long long>(dictionary->size()), options.out.c_str());
    std::printf("build_seconds=%.3f (rank 0: load %.3f, bin %.3f, exchange %.3f, cluster %.3f, gather %.3f)\n",
                timings.total, timings.load, timings.bin, timings.exchange, timings.cluster, timings.gather);
    std::printf("compute_seconds=%.3f (build_seconds without loading the pairs)\n", timings.total - timings.load);
    // CPU time of rank 0, writing the file included: what one core does, even on a shared machine.
    std::printf("cpu_seconds=%.3f (rank 0)\n", static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
  });
  return 0;
}

CommandRegistrar registrar(
    "build-dict", "Build the trajectory dictionary (paper Algorithm 1) from pair files", [](CLI::App& app) {
      auto options = std::make_shared<BuildDictOptions>();
      app.add_option("--pairs", options->inputs.pair_files,
                     "Pair shards (*.shard, from pack) or pair .npz files (history, future, source)")
          ->check(CLI::ExistingFile);
      app.add_option("--synthetic-pairs", options->inputs.synthetic_pairs,
                     "Instead of files: this many synthetic pairs")
          ->check(CLI::NonNegativeNumber);
      app.add_option("--synthetic-seed", options->inputs.synthetic_seed, "Seed of the synthetic pairs");
      app.add_option("--out", options->out, "Dictionary file to write")->required();
      app.add_option("--report", options->report, "Write the Table 1 report to REPORT.md and REPORT.csv");
      app.add_option("--seed", options->config.seed, "k-means++ seed (each bin uses seed and bin key)");
      app.add_option("--clusters", options->config.kmeans.n_clusters, "k-means clusters per bin")
          ->check(CLI::PositiveNumber);
      app.add_option("--max-iterations", options->config.kmeans.max_iterations, "Lloyd iteration cap")
          ->check(CLI::PositiveNumber);
      app.add_option("--tolerance", options->config.kmeans.tolerance, "Lloyd tolerance (relative to the data variance)")
          ->check(CLI::NonNegativeNumber);
      return CommandRunner([options] { return run_build_dict(*options); });
    });

}  // namespace
}  // namespace up::launch
