// The angle wraps of today's two geometry stacks, world::wrap_angle and sim::wrap_angle, both
// documented as "into [-π, π)": the boundary at ±π, whole turns, and values far from the range.
#include "core/simulation/geometry.h"
#include "core/world/polyline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace up {
namespace {

constexpr double kPi = std::numbers::pi;

template <class Wrap>
void expect_wraps_into_minus_pi_to_pi(Wrap wrap) {
  EXPECT_EQ(wrap(0.0), 0.0);
  EXPECT_EQ(wrap(-kPi), -kPi);  // the closed end stays
  EXPECT_EQ(wrap(kPi), -kPi);   // the open end goes to the closed one
  EXPECT_EQ(wrap(3.0 * kPi), -kPi);
  EXPECT_EQ(wrap(-3.0 * kPi), -kPi);
  EXPECT_NEAR(wrap(1.0), 1.0, 1e-15);
  EXPECT_NEAR(wrap(3.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap(-3.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap(2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap(-2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap(kPi + 0.25), -kPi + 0.25, 1e-12);
  EXPECT_NEAR(wrap(-kPi - 0.25), kPi - 0.25, 1e-12);
  EXPECT_NEAR(wrap(1e6), 1e6 - 2.0 * kPi * std::round(1e6 / (2.0 * kPi)), 1e-8);
}

TEST(WrapAngle, WorldWrapsIntoMinusPiToPi) { expect_wraps_into_minus_pi_to_pi([](double a) { return world::wrap_angle(a); }); }

TEST(WrapAngle, SimulationWrapsIntoMinusPiToPi) { expect_wraps_into_minus_pi_to_pi([](double a) { return sim::wrap_angle(a); }); }

TEST(WrapAngle, WorldLeavesAnglesInRangeUntouched) {
  for (double a : {-kPi, -1.0, -0.0, 0.5, 3.0, std::nextafter(kPi, 0.0)}) EXPECT_EQ(world::wrap_angle(a), a) << a;
}

}  // namespace
}  // namespace up
