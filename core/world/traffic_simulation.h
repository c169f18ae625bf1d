// Traffic on a RoadMap: vehicles and bicycles driven by IDM car-following with lane keeping,
// gap-checked lane changes, turns chosen at junctions, stops at red/yellow lights and for
// pedestrians on crosswalks, right of way at junctions (an unsignalised junction is an all-way
// stop served in arrival order; a left turn on green gives way to oncoming traffic; nobody enters
// a connector while a crossing one is still occupied before the conflict point); pedestrians
// crossing on their red phase; parked vehicles at the kerb.
// The result is a WorldLog at record_every × the simulation step, starting after a warm-up.
#pragma once

#include "core/tensor/random.h"
#include "core/world/agent_track.h"

namespace up::world {

// IDM: a = a_max [1 − (v/v0)^4 − (s*/gap)^2], s* = s0 + v T + v Δv / (2 √(a_max b)).
struct IdmParams {
  double max_accel = 1.5;      // a_max, m/s²
  double comfort_decel = 2.0;  // b, m/s²
  double time_headway = 1.4;   // T, s
  double min_gap = 2.0;        // s0, m
};
double idm_acceleration(const IdmParams& p, double speed, double desired_speed, double gap, double closing_speed);

struct TrafficConfig {
  double dt = 0.1;                  // simulation step, s
  int warmup_steps = 80;            // simulated, not recorded
  int steps = 101;                  // simulated after the warm-up
  int record_every = 1;             // log every k-th of them (a 20 Hz simulation logged at 10 Hz: 2)
  int vehicles = 40;                // placed at start (plus inflow)
  double inflow_per_lane_s = 0.08;  // spawn rate at map entries, vehicles/s per entry lane
  int bicycles = 2;
  int pedestrians = 6;
  int parked = 4;
  double lane_change_per_s = 0.03;  // base rate per vehicle, higher behind a slow leader
  double turn_weight = 0.35;        // relative weight of a left or right connector vs straight
  int approach_weight = 1;          // initial placement: a lane leading into a junction counts this many times
  double speed_factor_mean = 1.0;   // desired speed = limit × factor, factor ~ N(mean, 0.1)
};

// What happened during a simulation (warm-up included), so tests and reports can show that the
// rules really act. A stop is a vehicle coming to rest (< 0.3 m/s), attributed to the obstacle
// that held it; a give-way wait is counted when right of way starts to hold a slow vehicle.
struct TrafficEvents {
  int red_light_stops = 0;  // at a red or yellow light's stop line
  int stop_sign_stops = 0;  // at an unsignalised junction's line (all-way stop)
  int give_way_waits = 0;   // held (< 1 m/s) at a line by crossing or oncoming traffic with the right of way
  int crosswalk_stops = 0;  // before a crosswalk with a pedestrian on it
  int queue_stops = 0;      // behind another vehicle
  int lane_changes = 0;
  int left_turns = 0, right_turns = 0, straight_crossings = 0;  // connectors entered
};

// The map moves into the returned log; events (optional) receives the counts.
WorldLog simulate_traffic(RoadMap map, const TrafficConfig& config, Rng& rng, TrafficEvents* events = nullptr);

}  // namespace up::world
