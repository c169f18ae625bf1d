#include "core/model/kinematic_rollout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace up::model {
namespace {

bool inside(float value, float bound) { return value >= -bound && value <= bound; }

}  // namespace

Tensor rollout_forward(const Tensor& controls, const Tensor& initial_state, RolloutCache* cache,
                       const RolloutLimits& limits) {
  check_shape(controls, {-1, -1, 2}, "kinematic_rollout", "controls");
  const int64_t B = controls.dim(0), F = controls.dim(1);
  check_shape(initial_state, {B, 5}, "kinematic_rollout", "initial_state");
  const float two_pi = static_cast<float>(2.0 * std::numbers::pi);
  Tensor plan({B, F, 3});
  Tensor speed({B, F}), speed_raw({B, F}), heading({B, F});
  for (int64_t b = 0; b < B; ++b) {
    const float* s0 = initial_state.data() + b * 5;
    const float v0 = std::hypot(s0[3], s0[4]);
    double v_sum = 0.0, yaw_sum = 0.0, x_sum = 0.0, y_sum = 0.0;
    for (int64_t t = 0; t < F; ++t) {
      const float* c = controls.data() + (b * F + t) * 2;
      const float a = std::clamp(c[0], -limits.max_acceleration, limits.max_acceleration);
      v_sum += static_cast<double>(a * limits.dt);
      const float v_raw = v0 + static_cast<float>(v_sum);
      const float v = std::max(v_raw, 0.0f);
      const float k = std::clamp(c[1], -limits.max_curvature, limits.max_curvature);
      yaw_sum += static_cast<double>(k * v * limits.dt);
      const float yaw = std::fmod(s0[2] + static_cast<float>(yaw_sum), two_pi);
      x_sum += static_cast<double>(v * std::cos(yaw) * limits.dt);
      y_sum += static_cast<double>(v * std::sin(yaw) * limits.dt);
      float* p = plan.data() + (b * F + t) * 3;
      p[0] = s0[0] + static_cast<float>(x_sum);
      p[1] = s0[1] + static_cast<float>(y_sum);
      p[2] = yaw;
      speed[b * F + t] = v;
      speed_raw[b * F + t] = v_raw;
      heading[b * F + t] = yaw;
    }
  }
  if (cache) *cache = RolloutCache{controls, std::move(speed), std::move(speed_raw), std::move(heading)};
  return plan;
}

Tensor rollout_backward(const Tensor& dplan, const RolloutCache& cache, const RolloutLimits& limits) {
  const int64_t B = cache.controls.dim(0), F = cache.controls.dim(1);
  check_shape(dplan, {B, F, 3}, "kinematic_rollout", "dplan");
  Tensor dcontrols({B, F, 2});
  const float dt = limits.dt;
  for (int64_t b = 0; b < B; ++b) {
    // Reverse sweeps: g_x(s) = Σ_{t≥s} dx_t, then dψ_s, dω_s = dt Σ_{t≥s} dψ_t, dv_s, da_s.
    double gx = 0.0, gy = 0.0, g_yaw = 0.0, g_speed = 0.0;
    for (int64_t t = F - 1; t >= 0; --t) {
      const int64_t i = b * F + t;
      const float* dp = dplan.data() + i * 3;
      const float* c = cache.controls.data() + i * 2;
      const float v = cache.speed[i], yaw = cache.heading[i];
      const float cos_yaw = std::cos(yaw), sin_yaw = std::sin(yaw);
      gx += dp[0];
      gy += dp[1];
      // x_t += v cosψ dt, y_t += v sinψ dt
      float dv = dt * static_cast<float>(gx * cos_yaw + gy * sin_yaw);
      const float dyaw = dp[2] + dt * v * static_cast<float>(-gx * sin_yaw + gy * cos_yaw);
      g_yaw += dyaw;
      const float domega = dt * static_cast<float>(g_yaw);  // ψ_t = ψ0 + Σ ω dt
      const float k = std::clamp(c[1], -limits.max_curvature, limits.max_curvature);
      const float dk = domega * v;  // ω = k v
      dv += domega * k;
      const float dv_raw = cache.speed_raw[i] >= 0.0f ? dv : 0.0f;  // v = max(v_raw, 0)
      g_speed += dv_raw;
      const float da = dt * static_cast<float>(g_speed);  // v_raw_t = v0 + Σ a dt
      float* dc = dcontrols.data() + i * 2;
      dc[0] = inside(c[0], limits.max_acceleration) ? da : 0.0f;
      dc[1] = inside(c[1], limits.max_curvature) ? dk : 0.0f;
    }
  }
  return dcontrols;
}

}  // namespace up::model
