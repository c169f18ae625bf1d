#include "core/data/motion_type.h"

#include "core/geometry/angle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace up {

std::string_view motion_type_name(MotionType type) {
  switch (type) {
    case MotionType::kStationary: return "Stationary";
    case MotionType::kForward: return "Forward";
    case MotionType::kLeftTurn: return "Left Turn";
    case MotionType::kRightTurn: return "Right Turn";
  }
  return "?";
}

namespace {

// values[i] = sqrt(values[i]), i < m, several at a time: the compiler does not vectorise std::sqrt
// itself (it keeps the errno path for negative arguments). IEEE square roots are correctly
// rounded, so every width gives the same bits.
void square_roots(double* values, size_t m) {
  size_t k = 0;
#if defined(__AVX512F__)
  for (; k + 8 <= m; k += 8) _mm512_storeu_pd(values + k, _mm512_sqrt_pd(_mm512_loadu_pd(values + k)));
#elif defined(__AVX__)
  for (; k + 4 <= m; k += 4) _mm256_storeu_pd(values + k, _mm256_sqrt_pd(_mm256_loadu_pd(values + k)));
#elif defined(__SSE2__)
  for (; k + 2 <= m; k += 2) _mm_storeu_pd(values + k, _mm_sqrt_pd(_mm_loadu_pd(values + k)));
#endif
  for (; k < m; ++k) values[k] = std::sqrt(values[k]);
}

constexpr size_t kStepsPerChunk = 32;  // per-step terms computed side by side, then summed in step order

// The per-step terms of steps [first, first + m) (poses first−1 .. first+m−1): speed v_k and
// wrapped heading change dψ_k into speed[m], heading[m].
// v_k is glibc's hypotf of the float differences over dt: for finite arguments hypotf is the
// float rounding of the double square root of the exact-in-double sum of squares
// (sysdeps/ieee754/flt-32/e_hypotf.c; a float's square is exact in double, so the sum rounds once
// whether or not the compiler fuses it), computed here 8 steps side by side (the library call
// was a quarter of the classification); the non-finite cases go to the library.
void step_terms(const float* poses, size_t stride, size_t first, size_t m, double dt, double* speed, double* heading) {
  float dx[kStepsPerChunk], dy[kStepsPerChunk], distance[kStepsPerChunk];
  for (size_t k = 0; k < m; ++k) {
    const float* a = poses + (first + k - 1) * stride;
    const float* b = a + stride;
    dx[k] = b[0] - a[0];
    dy[k] = b[1] - a[1];
    heading[k] = static_cast<double>(b[2]) - a[2];
  }
  double squares[kStepsPerChunk];
  for (size_t k = 0; k < m; ++k) squares[k] = static_cast<double>(dx[k]) * dx[k] + static_cast<double>(dy[k]) * dy[k];
  square_roots(squares, m);
  for (size_t k = 0; k < m; ++k) distance[k] = static_cast<float>(squares[k]);
  bool rare = false;  // a non-finite distance or a heading change beyond ±π somewhere (branch-free scan)
  for (size_t k = 0; k < m; ++k)
    rare |= !(std::abs(distance[k]) <= std::numeric_limits<float>::max()) | !(std::abs(heading[k]) <= M_PI);
  if (rare)
    for (size_t k = 0; k < m; ++k) {
      if (!std::isfinite(distance[k])) distance[k] = std::hypot(dx[k], dy[k]);
      heading[k] = wrap_angle(heading[k]);
    }
  for (size_t k = 0; k < m; ++k) speed[k] = distance[k] / dt;
}

}  // namespace

MotionType classify_motion(std::span<const float> poses, int stride, double dt, const MotionThresholds& t) {
  if (stride < 3 || poses.size() < static_cast<size_t>(2 * stride) || poses.size() % static_cast<size_t>(stride) != 0)
    throw std::invalid_argument("classify_motion: need at least 2 poses of (x, y, psi)");
  const size_t n = poses.size() / static_cast<size_t>(stride);
  double speed_sum = 0, yaw_rate_sum = 0, curvature_sum = 0, heading_change = 0;
  double speed[kStepsPerChunk], heading[kStepsPerChunk], yaw_rate[kStepsPerChunk], curvature[kStepsPerChunk];
  for (size_t first = 1; first < n; first += kStepsPerChunk) {
    const size_t m = std::min(kStepsPerChunk, n - first);
    step_terms(poses.data(), static_cast<size_t>(stride), first, m, dt, speed, heading);
    for (size_t k = 0; k < m; ++k) {  // independent across steps: vectorised divisions
      yaw_rate[k] = heading[k] / dt;
      curvature[k] = yaw_rate[k] / std::max(speed[k], 0.1);
    }
    for (size_t k = 0; k < m; ++k) {  // the sums in step order, as ever
      speed_sum += speed[k];
      yaw_rate_sum += yaw_rate[k];
      curvature_sum += curvature[k];
      heading_change += heading[k];
    }
  }
  const double steps = static_cast<double>(n - 1);
  const double mean_speed = speed_sum / steps, mean_yaw_rate = yaw_rate_sum / steps,
               mean_curvature = curvature_sum / steps;
  if (mean_speed < t.stationary_speed) return MotionType::kStationary;
  if (heading_change > t.turn_heading || (mean_yaw_rate > t.turn_yaw_rate && mean_curvature > t.turn_curvature))
    return MotionType::kLeftTurn;
  if (heading_change < -t.turn_heading || (mean_yaw_rate < -t.turn_yaw_rate && mean_curvature < -t.turn_curvature))
    return MotionType::kRightTurn;
  return MotionType::kForward;
}

}  // namespace up
