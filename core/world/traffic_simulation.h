// Traffic on a RoadMap: vehicles and bicycles driven by IDM car-following with lane keeping,
// gap-checked lane changes, turns chosen at junctions, stops at red/yellow lights and for
// pedestrians on crosswalks; pedestrians crossing on their red phase; parked vehicles at the kerb.
// The result is a WorldLog at the simulation step (10 or 20 Hz), starting after a warm-up.
#pragma once

#include "core/random.h"
#include "core/world/agent_track.h"

namespace up::world {

// IDM: a = a_max [1 − (v/v0)^4 − (s*/gap)^2], s* = s0 + v T + v Δv / (2 √(a_max b)).
struct IdmParams {
  double max_accel = 1.5;     // a_max, m/s²
  double comfort_decel = 2.0; // b, m/s²
  double time_headway = 1.4;  // T, s
  double min_gap = 2.0;       // s0, m
};
double idm_acceleration(const IdmParams& p, double speed, double desired_speed, double gap, double closing_speed);

struct TrafficConfig {
  double dt = 0.1;                // simulation step, s
  int warmup_steps = 80;          // simulated, not recorded
  int steps = 101;                // recorded
  int vehicles = 40;              // placed at start (plus inflow)
  double inflow_per_lane_s = 0.08;// spawn rate at map entries, vehicles/s per entry lane
  int bicycles = 2;
  int pedestrians = 6;
  int parked = 4;
  double lane_change_per_s = 0.03;  // base rate per vehicle, higher behind a slow leader
  double turn_weight = 0.35;        // relative weight of a left or right connector vs straight
  double speed_factor_mean = 1.0;   // desired speed = limit × factor, factor ~ N(mean, 0.1)
};

// The map moves into the returned log.
WorldLog simulate_traffic(RoadMap map, const TrafficConfig& config, Rng& rng);

}  // namespace up::world
