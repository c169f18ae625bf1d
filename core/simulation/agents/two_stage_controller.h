// nuPlan's TwoStageController: the LQR tracker turns the plan into a command, the kinematic
// bicycle moves the ego one step with it.
#pragma once

#include "core/simulation/agents/kinematic_bicycle.h"
#include "core/simulation/agents/lqr_tracker.h"

namespace up::sim {

struct ControllerConfig {
  LqrConfig lqr{};
  BicycleConfig bicycle{};
};

EgoState advance_ego(const EgoState& state, const PlannedTrajectory& plan, double dt, const VehicleParameters& vehicle,
                     const ControllerConfig& config = {});

}  // namespace up::sim
