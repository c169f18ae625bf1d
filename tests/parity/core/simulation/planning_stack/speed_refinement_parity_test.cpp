// The speed refinement against independent references (tests/reference/speed_refinement_reference.py,
// numpy + scipy): 20 random problems (network plans snapped to a path with moving neighbours, smooth
// cruising, braking for a stopped vehicle), on the committed goldens
// (tests/reference/golden/speed_refinement/) and once more on a live re-run of the script when
// scipy is importable. Machinery: tests/common/golden.h.
//
// What "the same" means for Gauss–Newton with GF's fixed step 0.3 and 20 iterations: it does not
// reach the optimum (the cost falls by about half per step, and GF's stop rule, a relative change
// of 1e-3, fires far from it), so with GF's settings the reference is the same loop re-implemented
// in numpy, step by step: the cost after every step, the step it stopped at, the best step and the
// result. The optimum is checked on the same loop run until it settles (200 steps, no relative
// stop): where it settles, its speeds must be scipy.optimize.least_squares' optimum of the same
// cost within 1e-3 m/s. Near a discontinuity of the cost (acceleration bounds, the end term's dead
// band) the fixed-step loop never settles; those cases are compared step by step only.
#include "core/simulation/planning_stack/speed_refinement.h"
#include "tests/common/golden.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace up::sim {
namespace {

namespace fs = std::filesystem;
using testing::Golden;
using testing::ParityCase;

constexpr int kCases = 20;
// The goldens are float32: speeds (≤ 15 m/s) are stored to 1e-6 m/s, arc lengths (≤ 120 m) to
// 1e-5 m, costs to 1e-7 relative. Both sides compute in double on the same float32 inputs.
constexpr double kSpeedStorage = 1e-5;      // m/s
constexpr double kArcLengthStorage = 1e-4;  // m
constexpr double kCostStorage = 1e-6;       // relative
constexpr double kOptimumTolerance = 1e-3;  // m/s per speed (issue 16)

std::string case_name(int i) {
  char name[16];
  std::snprintf(name, sizeof(name), "case_%02d", i);
  return name;
}

StepVector step_vector(const Tensor& values) {
  EXPECT_EQ(values.numel(), kStackSteps);
  StepVector v = StepVector::Zero();
  for (int k = 0; k < std::min<int>(kStackSteps, static_cast<int>(values.numel())); ++k) v(k) = values[k];
  return v;
}

SpeedRefinementProblem problem_from(const Golden& golden) {
  SpeedRefinementProblem problem;
  problem.speed0 = golden.input("speed0")[0];
  problem.accel0 = golden.input("accel0")[0];
  problem.network_arc_lengths = step_vector(golden.input("network_arc_lengths"));
  problem.target_speeds = step_vector(golden.input("target_speeds"));
  const Tensor& occupancy = golden.input("occupancy");  // (30, 120)
  problem.occupancy.resize(kRefinementRows, kOccupancyCells);
  for (int t = 0; t < kRefinementRows; ++t)
    for (int j = 0; j < kOccupancyCells; ++j) problem.occupancy(t, j) = occupancy[t * kOccupancyCells + j];
  return problem;
}

GaussNewtonSettings until_settled() {
  GaussNewtonSettings settings;
  settings.max_iterations = 200;
  settings.relative_tolerance = 0.0;
  return settings;
}

::testing::AssertionResult near_everywhere(const char* what, const StepVector& actual, const StepVector& expected,
                                           double tolerance) {
  const double worst = (actual - expected).cwiseAbs().maxCoeff();
  std::printf("  %s: max abs %.3g\n", what, worst);
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": max abs difference " << worst << " > " << tolerance;
}

void check_case(const fs::path& dir, const std::string& name) {
  const Golden golden = Golden::load(dir / (name + ".safetensors"));
  const SpeedRefinementProblem problem = problem_from(golden);
  const StepVector initial = step_vector(golden.input("initial_speeds"));

  // GF's settings: the numpy loop, step by step.
  const SpeedRefinementResult gf = refine_speeds(problem, initial);
  EXPECT_FALSE(gf.solve_failed);
  EXPECT_EQ(gf.iterations, golden.metadata_int("gf_iterations"));
  EXPECT_EQ(gf.best_iteration, golden.metadata_int("gf_best_iteration"));
  EXPECT_EQ(gf.converged, golden.metadata_int("gf_converged") == 1);
  const Tensor& costs = golden.output("gf_costs");
  ASSERT_EQ(static_cast<int64_t>(gf.costs.size()), costs.numel());
  for (size_t i = 0; i < gf.costs.size(); ++i)
    EXPECT_NEAR(gf.costs[i], costs[static_cast<int64_t>(i)], kCostStorage * std::abs(gf.costs[i])) << "step " << i;
  EXPECT_TRUE(near_everywhere("gf speeds", gf.speeds, step_vector(golden.output("gf_speeds")), kSpeedStorage));
  EXPECT_TRUE(near_everywhere("gf arc lengths", gf.arc_lengths, step_vector(golden.output("gf_arc_lengths")),
                              kArcLengthStorage));

  // Run until it settles: where it does, scipy's optimum.
  const SpeedRefinementResult settled = refine_speeds(problem, initial, until_settled());
  EXPECT_EQ(settled.converged, golden.metadata_int("long_converged") == 1);
  if (settled.converged) {
    EXPECT_EQ(settled.iterations, golden.metadata_int("long_iterations"));
    const StepVector optimum = step_vector(golden.output("optimum_speeds")).cwiseMax(0.0);
    EXPECT_TRUE(near_everywhere("settled speeds vs scipy's optimum", settled.speeds, optimum, kOptimumTolerance));
    // Both costs are of the same function at (nearly) the same point: the loop stops once a step
    // changes E by < 1e-10, so its excess over the optimum is of that order.
    EXPECT_NEAR(settled.best_cost, golden.metadata_double("optimum_cost"), 1e-8);
  } else {
    EXPECT_TRUE(near_everywhere("unsettled speeds vs numpy's loop", settled.speeds,
                                step_vector(golden.output("long_speeds")), kSpeedStorage));
  }
}

std::vector<ParityCase> all_cases() {
  std::vector<ParityCase> cases;
  for (int i = 0; i < kCases; ++i) {
    const std::string name = case_name(i);
    cases.push_back({name, [name](const fs::path& dir) { check_case(dir, name); }});
  }
  return cases;
}

class SpeedRefinementParity : public ::testing::TestWithParam<ParityCase> {};

TEST_P(SpeedRefinementParity, CommittedGolden) { GetParam().check(testing::committed_golden_dir("speed_refinement")); }

INSTANTIATE_TEST_SUITE_P(Cases, SpeedRefinementParity, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) { return info.param.name; });

// The optimum comparison must not be vacuous: enough of the committed cases settle.
TEST(SpeedRefinementParitySet, SeveralCasesReachTheOptimum) {
  int settled = 0;
  for (int i = 0; i < kCases; ++i) {
    const Golden golden =
        Golden::load(testing::committed_golden_dir("speed_refinement") / (case_name(i) + ".safetensors"));
    const StepVector initial = step_vector(golden.input("initial_speeds"));
    settled += refine_speeds(problem_from(golden), initial, until_settled()).converged;
  }
  std::printf("%d of %d cases settle on scipy's optimum\n", settled, kCases);
  EXPECT_GE(settled, 5);
}

TEST(SpeedRefinementParityLive, RerunsTheReferenceScript) {
  testing::run_live_parity("speed_refinement_reference.py", all_cases(), "scipy");
}

}  // namespace
}  // namespace up::sim
