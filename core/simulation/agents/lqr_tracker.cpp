#include "core/simulation/agents/lqr_tracker.h"

#include "core/geometry/angle.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace up::sim {
namespace {

// Integration matrix C (K, K): profile_k = x0 + dt * sum_{j<k} rate_j for x = [x0, rate_0..rate_{K-2}].
Eigen::MatrixXd integration_matrix(int rows, double dt) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(rows, rows);
  for (int k = 0; k < rows; ++k) {
    c(k, 0) = 1.0;
    for (int j = 0; j < k; ++j) c(k, 1 + j) = dt;
  }
  return c;
}

// Solves min ||A x - y||^2 + x^T P x and returns C x (the integrated profile).
std::vector<double> regularised_profile(const Eigen::MatrixXd& a, const Eigen::VectorXd& y,
                                        const Eigen::MatrixXd& penalty, const Eigen::MatrixXd& integrate) {
  const Eigen::VectorXd x = (a.transpose() * a + penalty).ldlt().solve(a.transpose() * y);
  const Eigen::VectorXd profile = integrate * x;
  return {profile.data(), profile.data() + profile.size()};
}

}  // namespace

FittedProfiles fit_velocity_and_curvature(const std::vector<Pose>& poses, double dt, double jerk_penalty,
                                          double curvature_rate_penalty) {
  const int k_steps = static_cast<int>(poses.size()) - 1;  // K displacements, K unknowns each
  const Eigen::MatrixXd integrate = integration_matrix(k_steps, dt);

  // Speed: displacement_k = dt * v_k * (cos, sin)(theta_k); jerk = first difference of a / dt.
  Eigen::MatrixXd a_velocity(2 * k_steps, k_steps);  // (2K, K)
  Eigen::VectorXd y_velocity(2 * k_steps);           // (2K,)
  for (int k = 0; k < k_steps; ++k) {
    const Pose& p = poses[static_cast<size_t>(k)];
    const Pose& q = poses[static_cast<size_t>(k + 1)];
    a_velocity.row(2 * k) = dt * std::cos(p.heading) * integrate.row(k);
    a_velocity.row(2 * k + 1) = dt * std::sin(p.heading) * integrate.row(k);
    y_velocity(2 * k) = q.x - p.x;
    y_velocity(2 * k + 1) = q.y - p.y;
  }
  Eigen::MatrixXd jerk = Eigen::MatrixXd::Zero(std::max(k_steps - 2, 0), k_steps);  // (K-2, K) over a_0..a_{K-2}
  for (int j = 0; j + 2 < k_steps; ++j) {
    jerk(j, 1 + j) = -1.0 / dt;
    jerk(j, 2 + j) = 1.0 / dt;
  }
  FittedProfiles out;
  out.velocity = regularised_profile(a_velocity, y_velocity, jerk_penalty * jerk.transpose() * jerk, integrate);

  // Curvature: heading change_k = dt * v_k * kappa_k; penalty on curvature rate, 1e-10 on kappa_0.
  Eigen::MatrixXd a_curvature(k_steps, k_steps);  // (K, K)
  Eigen::VectorXd y_curvature(k_steps);           // (K,)
  for (int k = 0; k < k_steps; ++k) {
    a_curvature.row(k) = dt * out.velocity[static_cast<size_t>(k)] * integrate.row(k);
    y_curvature(k) = wrap_angle(poses[static_cast<size_t>(k + 1)].heading - poses[static_cast<size_t>(k)].heading);
  }
  Eigen::MatrixXd curvature_penalty = curvature_rate_penalty * Eigen::MatrixXd::Identity(k_steps, k_steps);
  curvature_penalty(0, 0) = 1e-10;
  out.curvature = regularised_profile(a_curvature, y_curvature, curvature_penalty, integrate);
  return out;
}

ControlCommand lqr_track(const EgoState& state, const PlannedTrajectory& plan, const VehicleParameters& vehicle,
                         const LqrConfig& config) {
  // Reference poses every dt from now, over at most 4 s of the plan (enough for the 1 s look-ahead).
  const int samples = std::max(2, static_cast<int>(std::min(plan.duration(), 4.0) / config.dt + 1e-9) + 1);
  std::vector<Pose> reference(static_cast<size_t>(samples));
  for (int k = 0; k < samples; ++k) reference[static_cast<size_t>(k)] = plan.at(k * config.dt);
  const FittedProfiles profiles =
      fit_velocity_and_curvature(reference, config.dt, config.jerk_penalty, config.curvature_rate_penalty);
  const size_t ahead = std::min<size_t>(static_cast<size_t>(config.horizon), profiles.velocity.size() - 1);
  return lqr_command(state, reference.front(), profiles.velocity[ahead], profiles.curvature, vehicle, config);
}

ControlCommand lqr_command(const EgoState& state, const Pose& reference, double reference_velocity,
                           const std::vector<double>& curvature, const VehicleParameters& vehicle,
                           const LqrConfig& config) {
  ControlCommand command;
  if (reference_velocity <= config.stopping_velocity && state.velocity <= config.stopping_velocity) {
    command.acceleration = -config.stopping_gain * (state.velocity - reference_velocity);
    return command;
  }
  // Longitudinal: one step with A = 1, B = horizon * dt.
  const double b_long = config.horizon * config.dt;
  command.acceleration = -(b_long * config.q_longitudinal) /
                         (b_long * config.q_longitudinal * b_long + config.r_longitudinal) *
                         (state.velocity - reference_velocity);

  // Lateral error state in the reference pose frame.
  const Vec2 d = state.rear_axle.position() - reference.position();
  const Eigen::Vector3d error(-std::sin(reference.heading) * d.x + std::cos(reference.heading) * d.y,
                              wrap_angle(state.rear_axle.heading - reference.heading), state.steering_angle);
  // Compose e_{k+1} = A_k e_k + B_k u + g_k over the horizon with a constant steering rate u.
  Eigen::Matrix3d a_total = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_total = Eigen::Vector3d::Zero(), g_total = Eigen::Vector3d::Zero();
  for (int k = 0; k < config.horizon; ++k) {
    const double v_k = state.velocity + command.acceleration * k * config.dt;
    const double kappa_k = curvature[std::min(static_cast<size_t>(k), curvature.size() - 1)];
    Eigen::Matrix3d a_k = Eigen::Matrix3d::Identity();
    a_k(0, 1) = v_k * config.dt;
    a_k(1, 2) = v_k * config.dt / vehicle.wheel_base;
    const Eigen::Vector3d b_k(0.0, 0.0, config.dt);
    const Eigen::Vector3d g_k(0.0, -v_k * kappa_k * config.dt, 0.0);
    a_total = a_k * a_total;
    b_total = a_k * b_total + b_k;
    g_total = a_k * g_total + g_k;
  }
  Eigen::Vector3d free_response = a_total * error + g_total;
  free_response(1) = wrap_angle(free_response(1));
  free_response(2) = wrap_angle(free_response(2));
  const Eigen::Vector3d q(config.q_lateral_error, config.q_heading_error, config.q_steering);
  const double gain_denominator = b_total.dot(q.cwiseProduct(b_total)) + config.r_lateral;
  command.steering_rate = -b_total.dot(q.cwiseProduct(free_response)) / gain_denominator;
  return command;
}

}  // namespace up::sim
