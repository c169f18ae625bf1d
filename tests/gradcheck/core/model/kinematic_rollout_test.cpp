#include "core/model/kinematic_rollout.h"

#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

#include <cmath>

namespace up::model {
namespace {

Tensor initial_states(int64_t batch) {
  Tensor s({batch, 5});
  for (int64_t b = 0; b < batch; ++b) {
    s[b * 5 + 2] = 0.3f * static_cast<float>(b);  // heading
    s[b * 5 + 3] = 2.0f + static_cast<float>(b);  // vx
    s[b * 5 + 4] = 0.5f;                          // vy
  }
  return s;
}

TEST(KinematicRolloutGradcheck, InsideTheClamps) {
  // Controls well inside the clamps and a speed that stays positive: every path is smooth.
  Tensor controls = testing::random_tensor({2, 12, 2}, 3, -0.4f, 0.4f);
  const Tensor state = initial_states(2);
  RolloutCache cache;
  testing::GradcheckCase c{
      .name = "kinematic roll-out",
      .inputs = {&controls},
      .forward = [&] { return rollout_forward(controls, state, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{rollout_backward(dy, cache)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
}

TEST(KinematicRolloutGradcheck, ClampedControlsAndStoppedSpeed) {
  // Accelerations beyond ±5 and curvatures beyond ±0.5 (zero gradient there) and strong braking
  // that stops the car (v clamped at 0): the finite differences see the same flat regions.
  Tensor controls = testing::random_tensor({2, 10, 2}, 5, -0.3f, 0.3f);
  for (int64_t t = 0; t < 10; ++t) {
    controls[t * 2] = t < 4 ? -9.0f : -3.0f;            // sample 0 brakes to a stop
    if (t % 3 == 0) controls[(10 + t) * 2 + 1] = 0.9f;  // sample 1 curvature clamped
  }
  const Tensor state = initial_states(2);
  RolloutCache cache;
  testing::GradcheckCase c{
      .name = "kinematic roll-out (clamped)",
      .inputs = {&controls},
      .forward = [&] { return rollout_forward(controls, state, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{rollout_backward(dy, cache)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
  for (int64_t t = 0; t < 4; ++t) EXPECT_EQ(rollout_backward(Tensor({2, 10, 3}, 1.0f), cache)[t * 2], 0.0f);
}

TEST(KinematicRollout, StraightLineAtConstantSpeed) {
  Tensor controls({1, 5, 2});
  Tensor state({1, 5}, std::vector<float>{1.0f, 2.0f, 0.0f, 3.0f, 4.0f});  // |v0| = 5
  Tensor plan = rollout_forward(controls, state, nullptr);
  for (int64_t t = 0; t < 5; ++t) {
    EXPECT_NEAR(plan[t * 3], 1.0f + 0.5f * static_cast<float>(t + 1), 1e-5);
    EXPECT_NEAR(plan[t * 3 + 1], 2.0f, 1e-6);
    EXPECT_EQ(plan[t * 3 + 2], 0.0f);
  }
}

}  // namespace
}  // namespace up::model
