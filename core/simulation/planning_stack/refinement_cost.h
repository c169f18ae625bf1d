// The cost of GameFormer-Planner's speed refinement (ref/gameformer_planner_loop.md §4; GF
// Planner/refinement.py with Theseus 0.1.3's weighting): seven residual terms over the 80 speeds
// ds_k along the fixed path, E = ½ Σ (w·r)², and their piecewise-linear Jacobians.
//
//   a_k = (ds_k − ds_{k−1}) / 0.1, ds_{−1} = v0        S_k = 0.1 · Σ_{i≤k} ds_i (arc length at (k+1)·0.1 s)
//   j_k = (a_k − a_{k−1}) / 0.1,   a_{−1} = a0
//
//   term                 rows  r                                                     w
//   speed ≥ 0 (hard)     80    ds_k · [ds_k < 0]                                     100
//   acceleration         80    a_k                                                   0.1
//   speed target         80    ds_k − vt_k                                           0.3
//   accel bounds (soft)  80    a_k · [a_k < −4 or a_k > 2.4]                         10
//   jerk                 80    j_k                                                   1
//   safety (hard)        8     Σ_j Ô[t, j] · (S_t + 4.049 − j) · [S_t + 4.049 > j],  100
//                              t ∈ {1, 3, 6, 9, 14, 19, 24, 29}
//   end                  1     e · [|e| > 3], e = S_79 − s_net_79                    3
//
// Every indicator is held constant when differentiating (as Theseus' autograd does), so each
// Jacobian is the linear map of its term with the masks of the current speeds. Double throughout.
#pragma once

#include "core/simulation/planning_stack/occupancy_grid.h"

#include <Eigen/Core>

#include <array>
#include <string_view>

namespace up::sim {

// What the refinement is given (GF RefinementPlanner.plan's inputs).
struct SpeedRefinementProblem {
  double speed0 = 0.0;             // v0, m/s: the ego's current vx (ego_agent_past[-1, 3])
  double accel0 = 0.0;             // a0, m/s²: the ego's current ax (ego_agent_past[-1, 5])
  StepVector network_arc_lengths;  // s_net (80,), m: the network plan snapped to the path, ≥ 0
  StepVector target_speeds;        // vt (80,), m/s: v_max at the network's s_net (not at S, (Q))
  OccupancyGrid occupancy;         // Ô (30, 120), refinement_occupancy()
};

enum class RefinementTerm { kSpeedNonnegative, kAcceleration, kSpeedTarget, kAccelerationBounds, kJerk, kSafety, kEnd };

struct RefinementTermSpec {
  RefinementTerm term;
  std::string_view name;
  int rows;
  double weight;  // w; the effective quadratic weight is w²
};
inline constexpr int kRefinementTerms = 7;
inline constexpr int kRefinementResiduals = 409;  // 5 · 80 + 8 + 1
// The terms in GF's order (the order of the stacked residual).
const std::array<RefinementTermSpec, kRefinementTerms>& refinement_terms();

inline constexpr std::array<int, 8> kSafetySteps = {1, 3, 6, 9, 14, 19, 24, 29};  // 0.2 .. 3.0 s
inline constexpr double kAccelerationLow = -4.0, kAccelerationHigh = 2.4;         // m/s²
inline constexpr double kEndDeadBand = 3.0;                                       // m

// One term, unweighted: r (rows,) and dr/d ds (rows, 80) at `speeds`.
struct TermLinearization {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
};
TermLinearization linearize_term(RefinementTerm term, const SpeedRefinementProblem& problem, const StepVector& speeds);

// Every term stacked in refinement_terms() order and weighted: w·r (409,) and w·J (409, 80).
void linearize_refinement(const SpeedRefinementProblem& problem, const StepVector& speeds, Eigen::VectorXd& residual,
                          Eigen::MatrixXd& jacobian);

// E = ½ ‖w·r‖² (Theseus' objective_value() / 2).
double refinement_cost(const SpeedRefinementProblem& problem, const StepVector& speeds);

}  // namespace up::sim
