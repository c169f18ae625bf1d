// The project's one angle wrap, up::wrap_angle, documented as [-π, π): the boundary at ±π and just
// beyond it, whole turns, values far from the range, and non-finite input.
#include "core/geometry/angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace up {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(WrapAngle, WrapsIntoMinusPiToPi) {
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_EQ(wrap_angle(-kPi), -kPi);  // the closed end stays
  EXPECT_EQ(wrap_angle(kPi), -kPi);   // the open end goes to the closed one
  EXPECT_EQ(wrap_angle(3.0 * kPi), -kPi);
  EXPECT_EQ(wrap_angle(-3.0 * kPi), -kPi);
  EXPECT_NEAR(wrap_angle(3.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi + 0.25), -kPi + 0.25, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi - 0.25), kPi - 0.25, 1e-12);
  EXPECT_NEAR(wrap_angle(1e6), 1e6 - 2.0 * kPi * std::round(1e6 / (2.0 * kPi)), 1e-8);
}

TEST(WrapAngle, LeavesAnglesInRangeUntouched) {
  // The simulator's copy (fmod on every call) moved these by an ulp, and nextafter(π, 0) to -π.
  for (double a : {-kPi, -1.0, -0.0, 1e-300, 0.5, 1.0, 3.0, std::nextafter(kPi, 0.0)}) EXPECT_EQ(wrap_angle(a), a) << a;
}

TEST(WrapAngle, JustBelowMinusPiStaysInRange) {
  // fmod(a + π, 2π) is a tiny negative number here and adding 2π rounds to 2π: both old copies
  // returned +π, outside their own documented range.
  const double below = std::nextafter(-kPi, -kInf);
  const double wrapped = wrap_angle(below);
  EXPECT_GE(wrapped, -kPi);
  EXPECT_LT(wrapped, kPi);
  EXPECT_EQ(wrapped, -kPi);
  for (double a = -kPi - 1e-12; a > -kPi - 1e-9; a -= 3.7e-11) {  // a band of values below -π
    EXPECT_GE(wrap_angle(a), -kPi) << a;
    EXPECT_LT(wrap_angle(a), kPi) << a;
  }
}

TEST(WrapAngle, JustAbovePiWrapsToMinusPi) {
  EXPECT_NEAR(wrap_angle(std::nextafter(kPi, kInf)), -kPi, 1e-15);
  for (double a = kPi; a < kPi + 1e-9; a += 3.7e-11) {
    EXPECT_GE(wrap_angle(a), -kPi) << a;
    EXPECT_LT(wrap_angle(a), kPi) << a;
  }
}

TEST(WrapAngle, NonFiniteGivesNaN) {
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(wrap_angle(kInf)));
  EXPECT_TRUE(std::isnan(wrap_angle(-kInf)));
}

}  // namespace
}  // namespace up
