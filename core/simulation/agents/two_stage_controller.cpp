#include "core/simulation/agents/two_stage_controller.h"

namespace up::sim {

EgoState advance_ego(const EgoState& state, const PlannedTrajectory& plan, double dt, const VehicleParameters& vehicle,
                     const ControllerConfig& config) {
  return propagate_bicycle(state, lqr_track(state, plan, vehicle, config.lqr), dt, vehicle, config.bicycle);
}

}  // namespace up::sim
