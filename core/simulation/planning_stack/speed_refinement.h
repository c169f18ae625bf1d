// GameFormer-Planner's speed refinement solver (ref/gameformer_planner_loop.md §4 "Solver"; GF
// Planner/refinement.py run through Theseus 0.1.3's GaussNewton + CholeskyDenseSolver):
// Gauss–Newton on refinement_cost.h's E over the 80 speeds, with no damping and no line search.
//
//   x⁰ = max(0, initial speeds); E_best = E_prev = E(x⁰), x_best = x⁰ (the start counts as a best)
//   for it = 1 .. max_iterations:
//     linearise at x (409 residuals, 80 speeds); solve (JᵀJ) δ = −Jᵀr by LLT (double)
//       a failed solve (not positive definite, or a non-finite δ) ends the loop: x_best is kept
//     x ← x + step·δ; E = E(x); if E < E_best: x_best = x
//     stop when E < abs, |E_prev − E| < abs, or |E_prev − E| / E_prev < rel (E_prev > 0); E_prev = E
//   speeds = max(0, x_best), arc lengths S_k = 0.1 · Σ_{i≤k} speeds_i
// JᵀJ is positive definite for finite inputs (the acceleration and target terms are always
// active), so a failed solve needs non-finite residuals, e.g. from overflowing inputs.
#pragma once

#include "core/simulation/planning_stack/refinement_cost.h"

#include <vector>

namespace up::sim {

// The defaults are GF's (refinement.py: step_size 0.3, max_iterations 20, rel_err_tolerance 1e-3;
// Theseus' abs_err_tolerance 1e-10).
struct GaussNewtonSettings {
  double step_size = 0.3;
  int max_iterations = 20;
  double relative_tolerance = 1e-3;
  double absolute_tolerance = 1e-10;
};

struct SpeedRefinementResult {
  StepVector speeds;          // ds* = max(0, x_best), m/s over each 0.1 s step
  StepVector arc_lengths;     // S_k, m along the path at (k+1)·0.1 s
  int iterations = 0;         // Gauss–Newton steps taken (0 .. max_iterations)
  int best_iteration = 0;     // the step that gave x_best; 0 = the initial guess
  double initial_cost = 0.0;  // E(x⁰)
  double best_cost = 0.0;     // E(x_best)
  std::vector<double> costs;  // E after each step, costs[0] = E(x⁰): iterations + 1 values
  bool converged = false;     // the stop rule ended the loop (false: iteration limit or failed solve)
  bool solve_failed = false;  // the linear solve failed; the result is the best iterate before it
};

// Throws std::invalid_argument "speed refinement: <field>: ..." when a value is not finite or the
// occupancy is not (30, 120).
SpeedRefinementResult refine_speeds(const SpeedRefinementProblem& problem, const StepVector& initial_speeds,
                                    const GaussNewtonSettings& settings = {});

}  // namespace up::sim
