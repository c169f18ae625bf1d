// PDM-Closed (ref/baselines.md §1): 3 paths (route centreline, -1 m, +1 m) x 5 IDM speed policies
// (0.2..1.0 of the lane limit; delta 10, a 1.5, b 3.0) rolled out 4 s against constant-velocity
// forecasts, each simulated through the LQR tracker and bicycle, scored with the same closed-loop
// metrics (M x (5 progress + 5 TTC + 2 comfort) / 12), the best one extended to 8 s and returned;
// an emergency brake when the best still collides within 2 s at low speed.
// Simplifications: the centreline is the scenario's route lane chain (no route correction or
// Dijkstra), red lights are stop lines at the red lane's start rather than the lane polygon.
#pragma once

#include "core/simulation/agents/idm_policy.h"
#include "core/simulation/agents/two_stage_controller.h"
#include "core/simulation/planners/planner.h"
#include "core/simulation/scenario/lane_path.h"
#include "core/simulation/scenario/path_lead.h"

#include <optional>
#include <vector>

namespace up::sim {

struct PdmConfig {
  std::vector<double> speed_fractions{0.2, 0.4, 0.6, 0.8, 1.0};
  std::vector<double> lateral_offsets{0.0, -1.0, 1.0};
  double fallback_speed_limit = 15.0;
  IdmParameters idm{15.0, 1.0, 1.5, 1.5, 3.0, 10.0};
  int proposal_steps = 40;  // 4 s scored
  int output_steps = 80;    // 8 s returned
  double map_radius = 50.0;
  double emergency_time = 2.0;   // s to an at-fault collision
  double emergency_speed = 5.0;  // m/s
};

class PdmClosedPlanner final : public Planner {
 public:
  explicit PdmClosedPlanner(PdmConfig config = {}) : config_(std::move(config)) {}
  std::string name() const override { return "pdm_closed"; }
  void initialize(const Scenario& scenario) override;
  PlannedTrajectory plan(const PlannerInput& input) override;

  struct Proposal {
    size_t path = 0;
    double target_velocity = 0.0;
    std::vector<double> x;    // (output_steps + 1,) rear-axle arc length along the path
    SimulationLog simulated;  // (proposal_steps + 1,) frames against the forecast
    double score = 0.0;
    double collision_time = -1.0;  // s to the first at-fault collision, -1 if none
  };
  const std::vector<Proposal>& last_proposals() const { return proposals_; }

 private:
  // IDM along one path; hits[t / 2] = the path's corridor table at even step t (lead every 2 steps).
  std::vector<double> roll_out(double x0, double v0, double target_velocity,
                               const std::vector<std::vector<CorridorHit>>& hits) const;
  SimulationLog simulate(const std::vector<Pose>& poses, const EgoState& start,
                         const std::vector<std::vector<PathObstacle>>& forecast) const;
  void score(const Scenario& scenario);
  PlannedTrajectory emergency_brake(const EgoState& ego) const;

  PdmConfig config_;
  VehicleParameters vehicle_;
  ControllerConfig controller_;
  std::optional<LanePath> centerline_;
  std::vector<Polyline> paths_;  // (3,) centreline and its offsets
  std::vector<Proposal> proposals_;
};

}  // namespace up::sim
