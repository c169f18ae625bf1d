// `uniplanner version`: prints the program and build facts (compiler flags matter for speed).
#include "launch/command_registry.h"

#include <Eigen/Core>

#include <iostream>

namespace up::launch {
namespace {
CommandRegistrar registrar("version", "Print the version and build configuration", [](CLI::App&) {
  return CommandRunner([] {
    std::cout << "uniplanner 0.1.0\n"
              << "eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION
              << ", simd " << Eigen::SimdInstructionSetsInUse() << "\n";
    return 0;
  });
});
}  // namespace
}  // namespace up::launch
