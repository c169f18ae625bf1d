// The Intelligent Driver Model (ref/gameformer.md §6.4, ref/baselines.md §1.4/§2.3):
//   s* = s0 + v T + v (v - v_lead) / (2 sqrt(a b)),  s = max(gap, s0),
//   dv/dt = a [1 - (v / v0)^delta - (s* / s)^2], clipped to [-b, a].
// Used by the reactive agents (nuPlan's parameters), the IDM planner and PDM-Closed.
#pragma once

namespace up::sim {

struct IdmParameters {
  double target_velocity = 10.0;  // v0, m/s
  double min_gap = 1.0;           // s0, m
  double headway_time = 1.5;      // T, s
  double accel_max = 1.0;         // a, m/s^2
  double decel_max = 2.0;         // b, m/s^2 (positive)
  double exponent = 4.0;          // delta
};

// `gap` is bumper to bumper (lead rear minus own front); lead_velocity is along the own heading.
double idm_acceleration(double velocity, double gap, double lead_velocity, const IdmParameters& p);

}  // namespace up::sim
