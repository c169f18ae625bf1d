// `uniplanner query-dict`: top-K retrieval from a dictionary for query histories.
//   build/uniplanner query-dict --dict d.updict --pairs queries.npz --top-k 9 --alpha 0.3
//   build/uniplanner query-dict --dict d.updict --synthetic-queries 4096 --repeat 20   (throughput)
#include "core/dictionary/dictionary_retrieval.h"
#include "core/world/unicycle_pairs.h"
#include "launch/command_registry.h"
#include "storage/dictionary_file.h"
#include "storage/pair_npz.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>

namespace up::launch {
namespace {

struct QueryDictOptions {
  std::string dictionary;
  std::string pairs;
  int64_t synthetic_queries = 0;
  uint64_t synthetic_seed = 2;
  RetrievalConfig retrieval;
  int show = 3;
  int repeat = 1;
};

Tensor load_queries(const QueryDictOptions& options) {
  const std::vector<TrajectoryPair> pairs =
      options.pairs.empty() ? generate_synthetic_pairs({options.synthetic_queries, options.synthetic_seed})
                            : storage::read_pairs_npz(options.pairs);
  if (pairs.empty()) throw std::invalid_argument("query-dict: no queries (give --pairs or --synthetic-queries)");
  Tensor histories({static_cast<int64_t>(pairs.size()), kHistorySteps, kHistoryFeatures});  // (B, 20, 5)
  for (size_t i = 0; i < pairs.size(); ++i)
    std::copy(pairs[i].history.begin(), pairs[i].history.end(), histories.data() + i * pairs[i].history.size());
  return histories;
}

int run_query_dict(const QueryDictOptions& options) {
  const TrajectoryDictionary dictionary = storage::read_dictionary_file(options.dictionary);
  const DictionaryRetriever retriever(dictionary);
  const Tensor queries = load_queries(options);
  RetrievalResult result;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int r = 0; r < options.repeat; ++r) retriever.retrieve_into(queries, options.retrieval, &result);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const int64_t batch = queries.dim(0), k = options.retrieval.top_k;
  for (int64_t q = 0; q < std::min<int64_t>(batch, options.show); ++q) {
    std::printf("query %lld:", static_cast<long long>(q));
    for (int64_t j = 0; j < k; ++j) std::printf(" %d(%.9g)", result.indices[q * k + j], result.scores[q * k + j]);
    std::printf("\n");
  }
  std::printf("entries=%lld queries=%lld top_k=%lld alpha=%.3f repeat=%d seconds=%.4f\n",
              static_cast<long long>(retriever.size()), static_cast<long long>(batch), static_cast<long long>(k),
              options.retrieval.alpha, options.repeat, seconds);
  std::printf("retrieval_queries_per_s=%.0f\n", static_cast<double>(batch) * options.repeat / seconds);
  // Per second of this process's CPU time: what one core gives when it is not shared.
  std::printf("retrieval_queries_per_cpu_s=%.0f\n", static_cast<double>(batch) * options.repeat / cpu_seconds);
  return 0;
}

CommandRegistrar registrar(
    "query-dict", "Retrieve the top-K dictionary entries for query histories", [](CLI::App& app) {
      auto options = std::make_shared<QueryDictOptions>();
      app.add_option("--dict", options->dictionary, "Dictionary file (build-dict --out)")
          ->required()
          ->check(CLI::ExistingFile);
      app.add_option("--pairs", options->pairs, "Pair .npz whose histories are the queries")->check(CLI::ExistingFile);
      app.add_option("--synthetic-queries", options->synthetic_queries, "Instead: this many synthetic query histories");
      app.add_option("--synthetic-seed", options->synthetic_seed, "Seed of the synthetic queries");
      app.add_option("--top-k", options->retrieval.top_k, "Candidates per query (K)");
      app.add_option("--alpha", options->retrieval.alpha, "Weight of the feature similarity (α)");
      app.add_option("--show", options->show, "Print the results of the first this many queries");
      app.add_option("--repeat", options->repeat, "Run the batch this many times (throughput)")
          ->check(CLI::PositiveNumber);
      return CommandRunner([options] { return run_query_dict(*options); });
    });

}  // namespace
}  // namespace up::launch
