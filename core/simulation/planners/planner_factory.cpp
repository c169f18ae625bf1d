#include "core/simulation/planners/idm_planner.h"
#include "core/simulation/planners/log_replay_planner.h"
#include "core/simulation/planners/pdm_closed_planner.h"

#include <stdexcept>

namespace up::sim {

std::unique_ptr<Planner> make_rule_based_planner(const std::string& name) {
  if (name == "log_replay") return std::make_unique<LogReplayPlanner>();
  if (name == "idm") return std::make_unique<IdmPlanner>();
  if (name == "pdm_closed") return std::make_unique<PdmClosedPlanner>();
  throw std::invalid_argument("unknown planner '" + name + "' (known: log_replay, idm, pdm_closed)");
}

}  // namespace up::sim
