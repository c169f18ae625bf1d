// uniplanner: the command-line entry point. Subcommands register themselves
// (launch/command_registry.h); this file only parses and dispatches, and turns any exception
// into a one-line error naming the rank, and exit code 1 for the whole job (dist/communicator.h,
// end_job_after_error: a rank that failed alone does not leave the others waiting).
#include "core/tensor/allocation_policy.h"
#include "dist/communicator.h"
#include "launch/command_registry.h"

#include <algorithm>
#include <exception>
#include <map>

namespace up::launch {
std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}
}  // namespace up::launch

int main(int argc, char** argv) {
  using namespace up::launch;
  up::keep_freed_memory_for_reuse();  // training steps reuse warm pages (core/tensor/allocation_policy.h)
  CLI::App app{"uniplanner: train the UniPlanner motion planner (GFTM, S2D, HFTDN), data-parallel over MPI"};
  app.require_subcommand(1);
  std::vector<CommandSpec> specs = command_registry();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, CommandRunner> runners;
  for (const CommandSpec& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    runners[sub] = spec.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const std::exception& e) {
    return up::dist::end_job_after_error(e.what());
  }
  return 1;
}
