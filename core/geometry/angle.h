// The one angle wrap of the project: every heading difference, yaw rate and heading error goes
// through it. The range is [-π, π), as nuPlan's principal_value(angle, min_=-π): -π stays, π
// becomes -π.
//
//   wrap_angle(a) = a - 2π·floor((a + π) / 2π)   computed as fmod, exact for a already in range
#pragma once

#include <cmath>
#include <numbers>

namespace up {

// Into [-π, π) for every finite angle; NaN and ±inf give NaN. An angle already in range is
// returned unchanged (the common case: successive headings), without the fmod.
inline double wrap_angle(double angle) {
  constexpr double pi = std::numbers::pi;
  if (angle >= -pi && angle < pi) return angle;
  double wrapped = std::fmod(angle + pi, 2.0 * pi);  // (-2π, 2π)
  if (wrapped < 0.0) wrapped += 2.0 * pi;            // [0, 2π]: 2π when -tiny rounds up
  const double result = wrapped - pi;
  return result >= pi ? -pi : result;  // that rounded-up 2π is the closed end, -π
}

}  // namespace up
