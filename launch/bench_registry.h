// The nested `uniplanner bench <name>` benchmarks. Each lives in its own launch/bench_<name>.cpp
// and registers itself here with a static BenchRegistrar, exactly like a command
// (launch/command_registry.h); launch/command_bench.cpp adds them under `bench`.
// A benchmark prints its figures, and `samples_per_s=<x>` as its last line.
#pragma once

#include "launch/command_registry.h"

#include <string>
#include <vector>

namespace up::launch {

std::vector<CommandSpec>& bench_registry();

struct BenchRegistrar {
  BenchRegistrar(std::string name, std::string description, CommandSetup setup) {
    bench_registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace up::launch
