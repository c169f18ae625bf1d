// Every residual term of the speed refinement (refinement_cost.h) against central finite
// differences of its own residual, in double, at points away from the terms' kinks (each mask's
// argument is at least kKinkClearance from its threshold, asserted), with every mask exercised:
// negative speeds, accelerations beyond both bounds, occupied cells behind and beyond the front
// bumper, the end term on and off.
#include "core/simulation/planning_stack/refinement_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace up::sim {
namespace {

constexpr double kEpsilon = 1e-6;
constexpr double kKinkClearance = 1e-3;  // ≫ the largest change one ε makes (ε / 0.1 in a_k)

// e = S_79 − s_net_79 is `end_error` at `speeds`.
SpeedRefinementProblem make_problem(const StepVector& speeds, double end_error) {
  SpeedRefinementProblem problem;
  problem.speed0 = 8.0;
  problem.accel0 = 0.7;
  for (int k = 0; k < kStackSteps; ++k) {
    problem.target_speeds(k) = 9.0 + 0.01 * k;
    problem.network_arc_lengths(k) = 0.8 * (k + 1);
  }
  problem.network_arc_lengths(kStackSteps - 1) = kStackDt * speeds.sum() - end_error;
  problem.occupancy = OccupancyGrid::Zero(kRefinementRows, kOccupancyCells);
  for (int t = 0; t < kRefinementRows; ++t)
    for (int j = 6 + t / 3; j < 12 + t / 3; ++j) problem.occupancy(t, j) = 1.0;
  return problem;
}

// Speeds around 8 m/s with jumps (accelerations beyond both bounds) and three negative entries.
StepVector make_speeds() {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> wobble(-0.15, 0.15);
  StepVector speeds;
  for (int k = 0; k < kStackSteps; ++k) speeds(k) = 8.0 + 0.02 * k + wobble(rng);
  speeds(10) += 1.3;  // +13 m/s² into step 10, −13 out of it
  speeds(30) -= 0.9;
  speeds(50) = -0.4;
  speeds(51) = -0.2;
  speeds(70) = -1.1;
  return speeds;
}

// The smallest distance of any mask argument to its threshold.
double kink_distance(const SpeedRefinementProblem& problem, const StepVector& speeds) {
  double distance = INFINITY;
  double previous_speed = problem.speed0, s = 0.0;
  for (int k = 0; k < kStackSteps; ++k) {
    const double a = (speeds(k) - previous_speed) / kStackDt;
    distance =
        std::min({distance, std::abs(speeds(k)), std::abs(a - kAccelerationLow), std::abs(a - kAccelerationHigh)});
    previous_speed = speeds(k);
    s += speeds(k) * kStackDt;
    for (int t : kSafetySteps)
      if (t == k)
        for (int j = 0; j < kOccupancyCells; ++j)
          if (problem.occupancy(t, j) != 0.0) distance = std::min(distance, std::abs(s + kEgoFrontLength - j));
  }
  const double e = s - problem.network_arc_lengths(kStackSteps - 1);
  return std::min(distance, std::abs(std::abs(e) - kEndDeadBand));
}

::testing::AssertionResult jacobian_matches(RefinementTerm term, const SpeedRefinementProblem& problem,
                                            const StepVector& speeds) {
  const TermLinearization at = linearize_term(term, problem, speeds);
  double worst = 0.0;
  for (int i = 0; i < kStackSteps; ++i) {
    StepVector plus = speeds, minus = speeds;
    plus(i) += kEpsilon;
    minus(i) -= kEpsilon;
    const Eigen::VectorXd numeric =
        (linearize_term(term, problem, plus).residual - linearize_term(term, problem, minus).residual) / (2 * kEpsilon);
    for (int r = 0; r < numeric.size(); ++r) {
      const double analytic = at.jacobian(r, i);
      const double error = std::abs(analytic - numeric(r));
      worst = std::max(worst, error);
      if (error > 1e-5 * std::max(1.0, std::abs(analytic)))
        return ::testing::AssertionFailure()
               << "row " << r << ", column " << i << ": analytic " << analytic << ", numeric " << numeric(r);
    }
  }
  std::printf("  max |analytic - numeric| %.3g\n", worst);
  return ::testing::AssertionSuccess();
}

// Rows whose residual is not zero: a masked term must have some, else its test proves nothing.
int active_rows(RefinementTerm term, const SpeedRefinementProblem& problem, const StepVector& speeds) {
  return static_cast<int>((linearize_term(term, problem, speeds).residual.array() != 0.0).count());
}

class RefinementTermJacobian : public ::testing::TestWithParam<RefinementTermSpec> {};

TEST_P(RefinementTermJacobian, MatchesFiniteDifferencesAwayFromKinks) {
  const RefinementTerm term = GetParam().term;
  const StepVector speeds = make_speeds();
  for (const double end_error : {-10.0, 1.0}) {  // the end term on (|e| > 3) and off
    SCOPED_TRACE("end error " + std::to_string(end_error));
    const SpeedRefinementProblem problem = make_problem(speeds, end_error);
    ASSERT_GT(kink_distance(problem, speeds), kKinkClearance);
    const TermLinearization at = linearize_term(term, problem, speeds);
    ASSERT_EQ(at.residual.size(), GetParam().rows);
    ASSERT_EQ(at.jacobian.rows(), GetParam().rows);
    ASSERT_EQ(at.jacobian.cols(), kStackSteps);
    EXPECT_TRUE(jacobian_matches(term, problem, speeds));
  }
}

INSTANTIATE_TEST_SUITE_P(Terms, RefinementTermJacobian, ::testing::ValuesIn(refinement_terms()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(RefinementTermMasks, EveryMaskIsExercisedAtTheTestPoint) {
  const StepVector speeds = make_speeds();
  const SpeedRefinementProblem on = make_problem(speeds, -10.0), off = make_problem(speeds, 1.0);
  EXPECT_EQ(active_rows(RefinementTerm::kSpeedNonnegative, on, speeds), 3);
  EXPECT_GE(active_rows(RefinementTerm::kAccelerationBounds, on, speeds), 4);  // both bounds, twice
  const int safety = active_rows(RefinementTerm::kSafety, on, speeds);
  EXPECT_GT(safety, 0);
  EXPECT_LT(safety, static_cast<int>(kSafetySteps.size()));  // and rows whose cells are all ahead
  EXPECT_EQ(active_rows(RefinementTerm::kEnd, on, speeds), 1);
  EXPECT_EQ(active_rows(RefinementTerm::kEnd, off, speeds), 0);
}

// The stacked, weighted residual: its cost is refinement_cost, and Jᵀr is the cost's gradient.
TEST(RefinementCost, StackedLinearizationIsTheCostsGradient) {
  const StepVector speeds = make_speeds();
  const SpeedRefinementProblem problem = make_problem(speeds, -10.0);
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
  linearize_refinement(problem, speeds, residual, jacobian);
  ASSERT_EQ(residual.size(), kRefinementResiduals);
  EXPECT_NEAR(0.5 * residual.squaredNorm(), refinement_cost(problem, speeds), 1e-9 * refinement_cost(problem, speeds));
  const Eigen::VectorXd gradient = jacobian.transpose() * residual;
  for (int i = 0; i < kStackSteps; ++i) {
    StepVector plus = speeds, minus = speeds;
    plus(i) += kEpsilon;
    minus(i) -= kEpsilon;
    const double numeric = (refinement_cost(problem, plus) - refinement_cost(problem, minus)) / (2 * kEpsilon);
    EXPECT_NEAR(gradient(i), numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << "speed " << i;
  }
}

}  // namespace
}  // namespace up::sim
