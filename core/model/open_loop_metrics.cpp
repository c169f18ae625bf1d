#include "core/model/open_loop_metrics.h"

#include "core/geometry/angle.h"

#include <cmath>

namespace up::model {

OpenLoopMetrics open_loop_metrics(const Tensor& plan, const Tensor& ego_future, const Tensor& best_mode_mu,
                                  const Tensor& neighbors_future) {
  check_shape(plan, {-1, -1, 3}, "open_loop_metrics", "plan");
  const int64_t B = plan.dim(0), F = plan.dim(1);
  check_shape(ego_future, {B, F, 3}, "open_loop_metrics", "ego_future");
  check_shape(best_mode_mu, {B, -1, F, 2}, "open_loop_metrics", "best_mode_mu");
  const int64_t P = best_mode_mu.dim(1);
  check_shape(neighbors_future, {B, P, F, 3}, "open_loop_metrics", "neighbors_future");

  OpenLoopMetrics m;
  m.samples = B;
  for (int64_t b = 0; b < B; ++b) {
    for (int64_t t = 0; t < F; ++t) {
      const float* p = plan.data() + (b * F + t) * 3;
      const float* g = ego_future.data() + (b * F + t) * 3;
      const double distance = std::hypot(p[0] - g[0], p[1] - g[1]);
      const double heading_error = std::abs(wrap_angle(static_cast<double>(p[2]) - g[2]));
      m.planner_ade += distance;
      m.planner_ahe += heading_error;
      if (t == F - 1) {
        m.planner_fde += distance;
        m.planner_fhe += heading_error;
      }
    }
    for (int64_t n = 0; n < P; ++n) {
      const float* gt = neighbors_future.data() + (b * P + n) * F * 3;
      const float* mu = best_mode_mu.data() + (b * P + n) * F * 2;
      if (gt[0] == 0.0f) continue;  // neighbour invalid at the first future step
      double sum = 0.0, last = 0.0;
      for (int64_t t = 0; t < F; ++t) {
        const float* g = gt + t * 3;
        // pred ⊙ valid per coordinate: valid = (gt coordinate != 0)
        const float px = g[0] != 0.0f ? mu[t * 2] : 0.0f;
        const float py = g[1] != 0.0f ? mu[t * 2 + 1] : 0.0f;
        last = std::hypot(px - g[0], py - g[1]);
        sum += last;
      }
      m.predictor_ade += sum / static_cast<double>(F);
      m.predictor_fde += last;
      ++m.valid_neighbors;
    }
  }
  const double samples = static_cast<double>(B), steps = static_cast<double>(B * F);
  m.planner_ade /= steps;
  m.planner_ahe /= steps;
  m.planner_fde /= samples;
  m.planner_fhe /= samples;
  if (m.valid_neighbors > 0) {
    m.predictor_ade /= static_cast<double>(m.valid_neighbors);
    m.predictor_fde /= static_cast<double>(m.valid_neighbors);
  }
  return m;
}

}  // namespace up::model
