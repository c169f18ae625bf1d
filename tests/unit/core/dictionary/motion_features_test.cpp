// Motion features, clipping and binning on a hand-worked history (ref/uniplanner.md §6).
#include "core/dictionary/motion_features.h"

#include "core/dictionary/binning.h"

#include <gtest/gtest.h>

#include <cmath>

namespace up {
namespace {

// v = 10 m/s for steps 0..18 and 0 at step 19; ω = 0.25 rad/s for steps 0..18 and -0.05 at 19.
//   a_18 = (0 - 10)/0.1 = -100 -> clipped to -5;   ā = -5/19            = -0.263158
//   v̄ = (19·10 + 0)/20                                                  =  9.5
//   κ_t = 0.25/10 = 0.025 (t < 19); κ_19 = -0.05/max(0, 0.1) = -0.5      -> κ̄ = (19·0.025 - 0.5)/20 = -0.00125
//   ω̄ = (19·0.25 - 0.05)/20                                             =  0.235
//   α_18 = (-0.05 - 0.25)/0.1 = -3;  ᾱ = -3/19                           = -0.157895
// Bins with r = [2, 1, 0.02, 0.1, 0.1]:
//   floor(-0.1316) = -1, floor(9.5) = 9, floor(-0.0625) = -1, floor(2.35) = 2, floor(-1.579) = -2
std::array<float, 100> hand_worked_history() {
  std::array<float, 100> history{};
  for (int t = 0; t < 20; ++t) {
    history[t * 5 + 3] = t < 19 ? 10.0f : 0.0f;
    history[t * 5 + 4] = t < 19 ? 0.25f : -0.05f;
  }
  return history;
}

TEST(MotionFeatures, HandWorkedExampleWithClipping) {
  const MotionFeatures f = compute_motion_features(hand_worked_history().data(), MotionFeatureConfig{});
  EXPECT_NEAR(f[0], -5.0 / 19.0, 1e-6);
  EXPECT_NEAR(f[1], 9.5, 1e-6);
  EXPECT_NEAR(f[2], -0.00125, 1e-7);
  EXPECT_NEAR(f[3], 0.235, 1e-6);
  EXPECT_NEAR(f[4], -3.0 / 19.0, 1e-6);
  EXPECT_EQ(compute_bin_key(f, kPaperBinResolution), (BinKey{-1, 9, -1, 2, -2}));
}

TEST(MotionFeatures, ClipLimitsAreConfigurable) {
  MotionFeatureConfig loose;
  loose.max_acceleration = 1000;
  loose.max_curvature = 1000;
  const MotionFeatures f = compute_motion_features(hand_worked_history().data(), loose);
  EXPECT_NEAR(f[0], -100.0 / 19.0, 1e-5);              // the raw -100 m/s² step
  EXPECT_NEAR(f[2], (19 * 0.025 - 0.5) / 20.0, 1e-7);  // -0.05/0.1 = -0.5 is not clipped either way
}

TEST(MotionFeatures, BatchedMatchesSingle) {
  Tensor histories({2, 20, 5});
  const std::array<float, 100> h = hand_worked_history();
  std::copy(h.begin(), h.end(), histories.data() + 100);
  const Tensor features = compute_motion_features(histories, MotionFeatureConfig{});
  ASSERT_EQ(features.shape(), (Shape{2, 5}));
  const MotionFeatures single = compute_motion_features(h.data(), MotionFeatureConfig{});
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(features.at({0, j}), 0.0f);
    EXPECT_EQ(features.at({1, j}), single[j]);
  }
  EXPECT_THROW(compute_motion_features(Tensor({2, 19, 5}), MotionFeatureConfig{}), std::invalid_argument);
}

TEST(Binning, BoundariesFloorTowardsMinusInfinity) {
  EXPECT_EQ(compute_bin_key({2.0f, 3.0f, 0.0f, -0.0f, 0.05f}, kPaperBinResolution), (BinKey{1, 3, 0, 0, 0}));
  EXPECT_EQ(compute_bin_key({-1e-6f, -3.0f, -0.01f, -0.05f, -0.15f}, kPaperBinResolution),
            (BinKey{-1, -3, -1, -1, -2}));
}

TEST(Binning, RejectsNonFiniteFeaturesAndBadResolution) {
  EXPECT_THROW(compute_bin_key({NAN, 0, 0, 0, 0}, kPaperBinResolution), std::invalid_argument);
  EXPECT_THROW(compute_bin_key({0, INFINITY, 0, 0, 0}, kPaperBinResolution), std::invalid_argument);
  EXPECT_THROW(compute_bin_key({0, 0, 0, 0, 0}, {2.0, 0.0, 0.02, 0.1, 0.1}), std::invalid_argument);
  EXPECT_THROW(compute_bin_key({1e12f, 0, 0, 0, 0}, kPaperBinResolution), std::invalid_argument);
}

TEST(Binning, KeyHashAndStringDependOnEveryComponent) {
  const BinKey a{1, 2, 3, 4, 5};
  BinKey b = a;
  b[4] = 6;
  EXPECT_NE(bin_key_hash(a), bin_key_hash(b));
  EXPECT_EQ(bin_key_string(a), "(1, 2, 3, 4, 5)");
}

}  // namespace
}  // namespace up
