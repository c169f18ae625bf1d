// classify_motion against the plain per-step formula it was written as (glibc's hypotf, one step
// at a time), to the last bit of its means: each threshold is set to the reference's own mean and
// to the next double above it, so a result differing by one ulp in either direction changes the
// type and fails the test.
#include "core/data/motion_type.h"

#include "core/tensor/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace up {
namespace {

struct ReferenceMeans {
  double speed = 0, yaw_rate = 0, curvature = 0, heading_change = 0;
};

// The formula of core/data/motion_type.h, step by step, with the library's hypot.
ReferenceMeans reference_means(const std::vector<float>& poses, int stride, double dt) {
  const size_t n = poses.size() / static_cast<size_t>(stride);
  ReferenceMeans sums;
  for (size_t k = 1; k < n; ++k) {
    const float* a = poses.data() + (k - 1) * stride;
    const float* b = a + stride;
    const double v = std::hypot(b[0] - a[0], b[1] - a[1]) / dt;
    double dpsi = static_cast<double>(b[2]) - a[2];
    if (std::abs(dpsi) > M_PI) dpsi = std::remainder(dpsi, 2.0 * M_PI);
    const double omega = dpsi / dt;
    sums.speed += v;
    sums.yaw_rate += omega;
    sums.curvature += omega / std::max(v, 0.1);
    sums.heading_change += dpsi;
  }
  const double steps = static_cast<double>(n - 1);
  return {sums.speed / steps, sums.yaw_rate / steps, sums.curvature / steps, sums.heading_change};
}

// Random poses: steps of 0 to 3 m (some exactly 0), headings that sometimes jump past ±π.
std::vector<float> random_poses(Rng& rng, int n, int stride) {
  std::vector<float> poses(static_cast<size_t>(n * stride), 0.0f);
  float x = rng.uniform(-50, 50), y = rng.uniform(-50, 50), psi = rng.uniform(-3, 3);
  const float scale = rng.uniform() < 0.3f ? 0.02f : 3.0f;
  for (int k = 0; k < n; ++k) {
    if (rng.uniform() > 0.1f) x += scale * rng.uniform(-1, 1), y += scale * rng.uniform(-1, 1);
    psi += rng.uniform() < 0.05f ? rng.uniform(-7, 7) : rng.uniform(-0.05f, 0.05f);
    poses[k * stride] = x, poses[k * stride + 1] = y, poses[k * stride + 2] = psi;
  }
  return poses;
}

MotionType classify(const std::vector<float>& poses, int stride, const MotionThresholds& t) {
  return classify_motion(poses, stride, 0.1f, t);
}

TEST(MotionType, MeansMatchThePlainFormulaToTheBit) {
  Rng rng(7, 1);
  const double dt = 0.1f;
  for (int trial = 0; trial < 4000; ++trial) {
    const int stride = trial % 2 ? 5 : 3, n = trial % 2 ? 20 : 80;
    const std::vector<float> poses = random_poses(rng, n, stride);
    const ReferenceMeans r = reference_means(poses, stride, dt);
    const double above_speed = std::nextafter(r.speed, std::numeric_limits<double>::infinity());
    // Stationary exactly when the mean speed is below the threshold.
    EXPECT_NE(classify(poses, stride, {.stationary_speed = r.speed}), MotionType::kStationary) << trial;
    EXPECT_EQ(classify(poses, stride, {.stationary_speed = above_speed}), MotionType::kStationary) << trial;
    // Moving (threshold 0): a turn exactly when the net heading change exceeds the threshold.
    const double h = std::abs(r.heading_change);
    const MotionThresholds only_heading{.stationary_speed = -1, .turn_heading = h, .turn_yaw_rate = 1e300};
    const MotionType turn = r.heading_change > 0 ? MotionType::kLeftTurn : MotionType::kRightTurn;
    if (h > 0) {
      EXPECT_EQ(classify(poses, stride,
                         {.stationary_speed = -1, .turn_heading = std::nextafter(h, 0.0), .turn_yaw_rate = 1e300}),
                turn)
          << trial;
    }
    EXPECT_EQ(classify(poses, stride, only_heading), MotionType::kForward) << trial;
    // The yaw-rate and curvature rule, with the heading rule off.
    const double w = std::abs(r.yaw_rate), c = std::abs(r.curvature);
    const MotionType by_rate = r.yaw_rate > 0 && r.curvature > 0   ? MotionType::kLeftTurn
                               : r.yaw_rate < 0 && r.curvature < 0 ? MotionType::kRightTurn
                                                                   : MotionType::kForward;
    EXPECT_EQ(classify(poses, stride,
                       {.stationary_speed = -1,
                        .turn_heading = 1e300,
                        .turn_yaw_rate = std::nextafter(w, 0.0),
                        .turn_curvature = std::nextafter(c, 0.0)}),
              w > 0 && c > 0 ? by_rate : MotionType::kForward)
        << trial;
    EXPECT_EQ(classify(poses, stride,
                       {.stationary_speed = -1, .turn_heading = 1e300, .turn_yaw_rate = w, .turn_curvature = 0}),
              MotionType::kForward)
        << trial;
  }
}

TEST(MotionType, NonFiniteStepsTakeTheLibraryPath) {
  // dx = NaN, dy = 3e38 − (−3e38) = infinity in float: hypotf(NaN, inf) is +inf (C99 Annex F),
  // the square root of the sum of squares NaN. With speed inf the curvature term is ω / inf = 0
  // and the yaw-rate rule (ω = 0.1 > 0.05, κ = 0 > −1) makes it a left turn; a NaN speed would
  // make the curvature NaN and the pair Forward.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> poses = {0, -3e38f, 0, nan, 3e38f, 0.01f};
  const MotionThresholds thresholds{
      .stationary_speed = -1, .turn_heading = 1e300, .turn_yaw_rate = 0.05, .turn_curvature = -1};
  EXPECT_EQ(classify(poses, 3, thresholds), MotionType::kLeftTurn);
}

TEST(MotionType, RejectsTooFewPoses) {
  EXPECT_THROW(classify_motion(std::vector<float>{0, 0, 0}, 3, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace up
