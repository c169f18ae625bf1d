#include "core/simulation/planning_stack/refinement_cost.h"

#include <cmath>

namespace up::sim {

namespace {

constexpr int N = kStackSteps;
constexpr double kInverseDt = 1.0 / kStackDt;

// The speeds' derived quantities every term reads.
struct Kinematics {
  StepVector acceleration;  // a_k
  StepVector jerk;          // j_k
  StepVector arc_length;    // S_k
};

Kinematics kinematics(const SpeedRefinementProblem& problem, const StepVector& ds) {
  Kinematics k;
  double previous_speed = problem.speed0, previous_accel = problem.accel0, s = 0.0;
  for (int i = 0; i < N; ++i) {
    k.acceleration(i) = (ds(i) - previous_speed) / kStackDt;
    k.jerk(i) = (k.acceleration(i) - previous_accel) / kStackDt;
    s += ds(i) * kStackDt;
    k.arc_length(i) = s;
    previous_speed = ds(i);
    previous_accel = k.acceleration(i);
  }
  return k;
}

bool outside_acceleration_bounds(double a) { return a < kAccelerationLow || a > kAccelerationHigh; }

// (80, 80) d a / d ds: 10 on the diagonal, −10 below it.
Eigen::MatrixXd acceleration_jacobian() {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(N, N);
  for (int i = 0; i < N; ++i) {
    d(i, i) = kInverseDt;
    if (i > 0) d(i, i - 1) = -kInverseDt;
  }
  return d;
}

// One safety row: Σ_j Ô[t, j]·(front − j) over the cells the front bumper has passed the start of,
// and how many of them there are (the row's slope in S_t).
struct SafetyRow {
  double residual = 0.0;
  double active_cells = 0.0;
};

SafetyRow safety_row(const SpeedRefinementProblem& problem, int t, double arc_length) {
  SafetyRow row;
  const double front = arc_length + kEgoFrontLength;
  for (int j = 0; j < problem.occupancy.cols(); ++j) {
    const double cell = problem.occupancy(t, j);
    if (cell != 0.0 && front > j) {
      row.residual += (front - j) * cell;
      row.active_cells += cell;
    }
  }
  return row;
}

// The term's residual, and its Jacobian when `jacobian` is given.
Eigen::VectorXd term_residual(RefinementTerm term, const SpeedRefinementProblem& problem, const StepVector& ds,
                              const Kinematics& k, Eigen::MatrixXd* jacobian) {
  Eigen::VectorXd r;
  switch (term) {
    case RefinementTerm::kSpeedNonnegative: {
      r = ds.cwiseMin(0.0);  // ds · [ds < 0]
      if (jacobian) *jacobian = (ds.array() < 0.0).cast<double>().matrix().asDiagonal();
      break;
    }
    case RefinementTerm::kAcceleration: {
      r = k.acceleration;
      if (jacobian) *jacobian = acceleration_jacobian();
      break;
    }
    case RefinementTerm::kSpeedTarget: {
      r = ds - problem.target_speeds;
      if (jacobian) *jacobian = Eigen::MatrixXd::Identity(N, N);
      break;
    }
    case RefinementTerm::kAccelerationBounds: {
      const Eigen::ArrayXd mask = k.acceleration.unaryExpr(&outside_acceleration_bounds).cast<double>().array();
      r = (k.acceleration.array() * mask).matrix();
      if (jacobian) *jacobian = mask.matrix().asDiagonal() * acceleration_jacobian();
      break;
    }
    case RefinementTerm::kJerk: {
      r = k.jerk;
      if (jacobian) {
        static const Eigen::MatrixXd d = acceleration_jacobian();
        static const Eigen::MatrixXd jerk_jacobian = d * d;  // j = D·a + const, a = D·ds + const
        *jacobian = jerk_jacobian;
      }
      break;
    }
    case RefinementTerm::kSafety: {
      r.resize(static_cast<int>(kSafetySteps.size()));
      if (jacobian) jacobian->setZero(r.size(), N);
      for (int m = 0; m < r.size(); ++m) {
        const int t = kSafetySteps[static_cast<size_t>(m)];
        const SafetyRow row = safety_row(problem, t, k.arc_length(t));
        r(m) = row.residual;
        // dS_t / d ds_i = 0.1 for i ≤ t
        if (jacobian) jacobian->row(m).head(t + 1).setConstant(kStackDt * row.active_cells);
      }
      break;
    }
    case RefinementTerm::kEnd: {
      const double e = k.arc_length(N - 1) - problem.network_arc_lengths(N - 1);
      const bool active = std::abs(e) > kEndDeadBand;
      r = Eigen::VectorXd::Constant(1, active ? e : 0.0);
      if (jacobian) *jacobian = Eigen::MatrixXd::Constant(1, N, active ? kStackDt : 0.0);
      break;
    }
  }
  return r;
}

}  // namespace

const std::array<RefinementTermSpec, kRefinementTerms>& refinement_terms() {
  static const std::array<RefinementTermSpec, kRefinementTerms> terms = {{
      {RefinementTerm::kSpeedNonnegative, "speed_nonnegative", N, 100.0},
      {RefinementTerm::kAcceleration, "acceleration", N, 0.1},
      {RefinementTerm::kSpeedTarget, "speed_target", N, 0.3},
      {RefinementTerm::kAccelerationBounds, "acceleration_bounds", N, 10.0},
      {RefinementTerm::kJerk, "jerk", N, 1.0},
      {RefinementTerm::kSafety, "safety", static_cast<int>(kSafetySteps.size()), 100.0},
      {RefinementTerm::kEnd, "end", 1, 3.0},
  }};
  return terms;
}

TermLinearization linearize_term(RefinementTerm term, const SpeedRefinementProblem& problem, const StepVector& speeds) {
  TermLinearization out;
  out.residual = term_residual(term, problem, speeds, kinematics(problem, speeds), &out.jacobian);
  return out;
}

void linearize_refinement(const SpeedRefinementProblem& problem, const StepVector& speeds, Eigen::VectorXd& residual,
                          Eigen::MatrixXd& jacobian) {
  const Kinematics k = kinematics(problem, speeds);
  residual.resize(kRefinementResiduals);
  jacobian.resize(kRefinementResiduals, N);
  int row = 0;
  Eigen::MatrixXd term_jacobian;
  for (const RefinementTermSpec& spec : refinement_terms()) {
    residual.segment(row, spec.rows) = spec.weight * term_residual(spec.term, problem, speeds, k, &term_jacobian);
    jacobian.middleRows(row, spec.rows) = spec.weight * term_jacobian;
    row += spec.rows;
  }
}

double refinement_cost(const SpeedRefinementProblem& problem, const StepVector& speeds) {
  const Kinematics k = kinematics(problem, speeds);
  double sum = 0.0;
  for (const RefinementTermSpec& spec : refinement_terms())
    sum += (spec.weight * term_residual(spec.term, problem, speeds, k, nullptr)).squaredNorm();
  return 0.5 * sum;
}

}  // namespace up::sim
