// The Gauss–Newton loop's edges (speed_refinement.h): a start that is already the optimum, the
// E_prev = 0 guard, a failed linear solve, the clamped start and output. Parity with numpy and
// scipy on random problems is tests/parity/core/simulation/planning_stack/speed_refinement_parity_test.cpp.
#include "core/simulation/planning_stack/speed_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace up::sim {
namespace {

// Cruising at exactly the target with a consistent network plan: every residual is 0 at ds = 10.
SpeedRefinementProblem cruising(double speed) {
  SpeedRefinementProblem problem;
  problem.speed0 = speed;
  problem.accel0 = 0.0;
  problem.target_speeds.setConstant(speed);
  double s = 0.0;
  for (int k = 0; k < kStackSteps; ++k) {
    s += speed * kStackDt;
    problem.network_arc_lengths(k) = s;
  }
  problem.occupancy = OccupancyGrid::Zero(kRefinementRows, kOccupancyCells);
  return problem;
}

TEST(SpeedRefinement, AZeroCostStartStopsAtOnceAndIsTheBest) {
  const SpeedRefinementProblem problem = cruising(10.0);
  const SpeedRefinementResult result = refine_speeds(problem, StepVector::Constant(10.0));
  EXPECT_EQ(result.initial_cost, 0.0);
  EXPECT_EQ(result.iterations, 1);  // δ = 0, E = 0 < 1e-10
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.best_iteration, 0);
  EXPECT_EQ(result.speeds, StepVector::Constant(10.0));
  EXPECT_NEAR(result.arc_lengths(kStackSteps - 1), 80.0, 1e-9);
}

TEST(SpeedRefinement, ZeroPreviousCostDoesNotDivide) {
  // With the absolute tolerance at 0, E stays 0 and only the E_prev > 0 guard keeps the relative
  // test from 0 / 0: the loop runs to its limit with finite costs and keeps the start.
  GaussNewtonSettings settings;
  settings.absolute_tolerance = 0.0;
  const SpeedRefinementResult result = refine_speeds(cruising(10.0), StepVector::Constant(10.0), settings);
  EXPECT_EQ(result.iterations, settings.max_iterations);
  EXPECT_FALSE(result.converged);
  for (double cost : result.costs) EXPECT_EQ(cost, 0.0);
  EXPECT_EQ(result.best_iteration, 0);
}

TEST(SpeedRefinement, NegativeStartSpeedsAreClampedAndTheResultIsNonnegative) {
  StepVector initial = StepVector::Constant(10.0);
  initial(5) = -3.0;  // a plan point that snapped backwards
  const SpeedRefinementResult result = refine_speeds(cruising(10.0), initial);
  StepVector clamped = initial.cwiseMax(0.0);
  EXPECT_DOUBLE_EQ(result.initial_cost, refinement_cost(cruising(10.0), clamped));
  EXPECT_GE(result.speeds.minCoeff(), 0.0);
  EXPECT_LT(result.best_cost, result.initial_cost);
  EXPECT_GT(result.best_iteration, 0);
  double s = 0.0;
  for (int k = 0; k < kStackSteps; ++k) {
    s += result.speeds(k) * kStackDt;
    EXPECT_DOUBLE_EQ(result.arc_lengths(k), s);
  }
}

TEST(SpeedRefinement, AFailedSolveKeepsTheBestIterateSoFar) {
  // A finite but overflowing current speed makes the residuals infinite: the step is not finite,
  // the solve counts as failed and the start (the only iterate) is returned.
  SpeedRefinementProblem problem = cruising(10.0);
  problem.speed0 = 1e308;
  StepVector initial = StepVector::Constant(10.0);
  initial(3) = -1.0;
  const SpeedRefinementResult result = refine_speeds(problem, initial);
  EXPECT_TRUE(result.solve_failed);
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.best_iteration, 0);
  EXPECT_EQ(result.speeds, initial.cwiseMax(0.0));
  EXPECT_EQ(result.costs.size(), 1u);
}

TEST(SpeedRefinement, AMalformedProblemNamesItsField) {
  const auto message = [](const SpeedRefinementProblem& problem, const StepVector& initial) -> std::string {
    try {
      refine_speeds(problem, initial);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "no error";
  };
  const StepVector initial = StepVector::Constant(10.0);
  SpeedRefinementProblem nan_target = cruising(10.0);
  nan_target.target_speeds(7) = std::nan("");
  EXPECT_EQ(message(nan_target, initial), "speed refinement: target_speeds: not finite");
  SpeedRefinementProblem short_grid = cruising(10.0);
  short_grid.occupancy = OccupancyGrid::Zero(80, kOccupancyCells);  // the whole grid, not Ô
  EXPECT_EQ(message(short_grid, initial), "speed refinement: occupancy: expected shape (30, 120), got (80, 120)");
  StepVector nan_start = initial;
  nan_start(0) = INFINITY;
  EXPECT_EQ(message(cruising(10.0), nan_start), "speed refinement: initial_speeds: not finite");
}

TEST(SpeedRefinement, OccupancyAheadSlowsThePlan) {
  // A wall from 30 m in every refinement row: with the network plan at 10 m/s the front bumper
  // (S + 4.049) would pass 30 m at 2.6 s; the refinement brakes before it.
  SpeedRefinementProblem problem = cruising(10.0);
  problem.occupancy.rightCols(kOccupancyCells - 30).setOnes();
  const SpeedRefinementResult result = refine_speeds(problem, StepVector::Constant(10.0));
  EXPECT_FALSE(result.solve_failed);
  EXPECT_LT(result.best_cost, result.initial_cost);
  EXPECT_LT(result.arc_lengths(29), 30.0 - kEgoFrontLength + 1.0);
  EXPECT_LT(result.speeds(29), 10.0);
}

}  // namespace
}  // namespace up::sim
