// Subcommand registration for the uniplanner CLI.
//
// Each subcommand lives in its own launch/command_<name>.cpp and registers itself with a static
// CommandRegistrar: `setup` adds the subcommand's options to its CLI11 app and returns the
// function that runs it (return value = process exit code). Nothing else needs editing to add a
// command. A subcommand's body stays thin: build a config, call one function in phases/ or core/.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace up::launch {

using CommandRunner = std::function<int()>;
using CommandSetup = std::function<CommandRunner(CLI::App& subcommand)>;

struct CommandSpec {
  std::string name;
  std::string description;
  CommandSetup setup;
};

std::vector<CommandSpec>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string description, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace up::launch
