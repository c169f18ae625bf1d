#include "phases/phase_model.h"

namespace up::phases {

std::string_view phase_name(Phase phase) {
  switch (phase) {
    case Phase::kGftm: return "gftm";
    case Phase::kMain: return "main";
    case Phase::kHftdn: return "hftdn";
  }
  throw std::logic_error("phase_name: not a phase");
}

Phase phase_from_name(std::string_view name, std::string_view where) {
  for (Phase phase : {Phase::kGftm, Phase::kMain, Phase::kHftdn})
    if (phase_name(phase) == name) return phase;
  throw std::runtime_error(std::string(where) + ": unknown phase '" + std::string(name) +
                           "' (known: gftm, main, hftdn)");
}

const PhaseSchedule& schedule_of(const RunConfig& config, Phase phase) {
  switch (phase) {
    case Phase::kGftm: return config.gftm;
    case Phase::kMain: return config.main;
    case Phase::kHftdn: return config.hftdn;
  }
  throw std::logic_error("schedule_of: not a phase");
}

Stage stage_of(Phase phase) {
  switch (phase) {
    case Phase::kGftm: return Stage::kGftm;
    case Phase::kMain: return Stage::kMain;
    case Phase::kHftdn: return Stage::kHftdn;
  }
  throw std::logic_error("stage_of: not a phase");
}

std::string_view stage_name(Stage stage) {
  switch (stage) {
    case Stage::kGftm: return "gftm";
    case Stage::kMain: return "main";
    case Stage::kDictionary: return "dictionary";
    case Stage::kHftdn: return "hftdn";
  }
  throw std::logic_error("stage_name: not a stage");
}

}  // namespace up::phases
