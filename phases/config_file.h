// Reading a run's configuration (called by launch/ for train, eval and checkpoint): a YAML file (yaml-cpp) plus Hydra-style `key=value` overrides
// from the command line, applied in that order onto the defaults of RunConfig and then
// validated. Every error names the file and line (or "override"), the dotted key, and what was
// expected, e.g.
//   launch/configs/quickstart.yaml:12: unknown key 'gftm.epoch' (did you mean 'gftm.epochs'?)
//   override 'main.lr=fast': key 'main.lr': expected a finite number, got 'fast'
#pragma once

#include "phases/run_config.h"

#include <string>
#include <vector>

namespace up::phases {

// path may be empty (defaults only). Throws std::invalid_argument on any bad input.
RunConfig load_run_config(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace up::phases
