// `uniplanner bench <name> ...`: runs one registered benchmark (launch/bench_registry.h).
#include "launch/bench_registry.h"

#include <algorithm>
#include <map>
#include <memory>

namespace up::launch {

std::vector<CommandSpec>& bench_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

namespace {
CommandRegistrar registrar("bench", "Benchmarks (not timed tests): uniplanner bench <name> --help", [](CLI::App& app) {
  app.require_subcommand(1);
  auto runners = std::make_shared<std::map<CLI::App*, CommandRunner>>();
  std::vector<CommandSpec> specs = bench_registry();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const CommandSpec& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    (*runners)[sub] = spec.setup(*sub);
  }
  return CommandRunner([runners] {
    for (auto& [sub, run] : *runners)
      if (sub->parsed()) return run();
    return 1;
  });
});
}  // namespace

}  // namespace up::launch
