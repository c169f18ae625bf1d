#include "core/simulation/planning_stack/speed_refinement.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>
#include <string>

namespace up::sim {

namespace {

// JᵀJ (lower triangle) with each row of J summed over its non-zero span only: every row of the
// refinement's Jacobian is one contiguous band (at most 3 wide, except the safety rows and the
// end row), so this is about 12k multiply-adds instead of the 2.6M of a dense product.
Eigen::MatrixXd gauss_newton_matrix(const Eigen::MatrixXd& jacobian) {
  Eigen::MatrixXd hessian = Eigen::MatrixXd::Zero(kStackSteps, kStackSteps);
  for (int row = 0; row < jacobian.rows(); ++row) {
    int first = 0, last = kStackSteps - 1;
    while (first <= last && jacobian(row, first) == 0.0) ++first;
    while (last >= first && jacobian(row, last) == 0.0) --last;
    for (int i = first; i <= last; ++i)
      for (int k = first; k <= i; ++k) hessian(i, k) += jacobian(row, i) * jacobian(row, k);
  }
  return hessian;
}

// The Gauss–Newton step δ at x, or false when the solve fails.
bool gauss_newton_step(const SpeedRefinementProblem& problem, const StepVector& x, StepVector& delta) {
  Eigen::VectorXd residual;
  Eigen::MatrixXd jacobian;
  linearize_refinement(problem, x, residual, jacobian);
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(gauss_newton_matrix(jacobian));
  if (llt.info() != Eigen::Success) return false;
  delta = llt.solve(-(jacobian.transpose() * residual));
  return delta.allFinite();
}

bool stop_rule_met(double previous, double current, const GaussNewtonSettings& settings) {
  if (current < settings.absolute_tolerance) return true;
  const double change = std::abs(previous - current);
  if (change < settings.absolute_tolerance) return true;
  return previous > 0.0 && change / previous < settings.relative_tolerance;
}

// Throws std::invalid_argument "speed refinement: <field>: ..." for a malformed problem.
void validate(const SpeedRefinementProblem& problem, const StepVector& initial_speeds) {
  const auto reject = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("speed refinement: " + field + ": " + what);
  };
  if (!std::isfinite(problem.speed0)) reject("speed0", "not finite");
  if (!std::isfinite(problem.accel0)) reject("accel0", "not finite");
  if (!problem.network_arc_lengths.allFinite()) reject("network_arc_lengths", "not finite");
  if (!problem.target_speeds.allFinite()) reject("target_speeds", "not finite");
  if (!initial_speeds.allFinite()) reject("initial_speeds", "not finite");
  if (problem.occupancy.rows() != kRefinementRows || problem.occupancy.cols() != kOccupancyCells)
    reject("occupancy", "expected shape (" + std::to_string(kRefinementRows) + ", " + std::to_string(kOccupancyCells) +
                            "), got (" + std::to_string(problem.occupancy.rows()) + ", " +
                            std::to_string(problem.occupancy.cols()) + ")");
  if (!problem.occupancy.allFinite()) reject("occupancy", "not finite");
}

}  // namespace

SpeedRefinementResult refine_speeds(const SpeedRefinementProblem& problem, const StepVector& initial_speeds,
                                    const GaussNewtonSettings& settings) {
  validate(problem, initial_speeds);
  SpeedRefinementResult result;
  StepVector x = initial_speeds.cwiseMax(0.0);
  StepVector best = x;
  result.initial_cost = result.best_cost = refinement_cost(problem, x);
  result.costs.push_back(result.initial_cost);
  double previous = result.initial_cost;
  StepVector delta;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    if (!gauss_newton_step(problem, x, delta)) {
      result.solve_failed = true;
      break;
    }
    x += settings.step_size * delta;
    const double cost = refinement_cost(problem, x);
    result.iterations = it;
    result.costs.push_back(cost);
    if (cost < result.best_cost) {
      result.best_cost = cost;
      best = x;
      result.best_iteration = it;
    }
    if (stop_rule_met(previous, cost, settings)) {
      result.converged = true;
      break;
    }
    previous = cost;
  }
  result.speeds = best.cwiseMax(0.0);
  double s = 0.0;
  for (int k = 0; k < kStackSteps; ++k) {
    s += result.speeds(k) * kStackDt;
    result.arc_lengths(k) = s;
  }
  return result;
}

}  // namespace up::sim
