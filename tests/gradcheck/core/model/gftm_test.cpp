// Gradient checks of SmoothL1, L_Plan, max over steps and the whole GFTM pre-training model
// (GFTM + head + L_Plan), plus the frozen-GFTM contract: no backward work at all.
#include "core/model/gftm_pretraining.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

// Wraps a scalar loss as a (1) tensor output for the checker.
Tensor scalar(float value) { return Tensor({1}, {value}); }

TEST(SmoothL1Gradcheck, BothBranches) {
  // Values in [-3, 3) put differences on both sides of |d| = 1.
  Tensor prediction = testing::random_tensor({3, 7}, 1, -3.0f, 3.0f);
  const Tensor target = testing::random_tensor({3, 7}, 2, -1.0f, 1.0f);
  SmoothL1Cache cache;
  testing::GradcheckCase c{
      .name = "SmoothL1",
      .inputs = {&prediction},
      .forward = [&] { return scalar(smooth_l1_forward(prediction, target, &cache)); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{smooth_l1_backward(dy[0], cache)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
}

TEST(PlanLossGradcheck, PositionAndHeading) {
  Tensor predicted = testing::random_tensor({2, 6, 3}, 3, -2.5f, 2.5f);
  const Tensor target = testing::random_tensor({2, 6, 3}, 4);
  PlanLossCache cache;
  testing::GradcheckCase c{
      .name = "L_Plan",
      .inputs = {&predicted},
      .forward = [&] { return scalar(plan_loss_forward(predicted, target, &cache)); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{plan_loss_backward(dy[0], cache)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
}

TEST(MaxOverStepsGradcheck, RoutesToTheMaximum) {
  // Distinct values 0.05 apart (a permutation of a grid): no two are within the checker's ε, so
  // no central difference straddles a change of the maximum.
  Tensor x({5, 2, 3});
  for (int64_t k = 0; k < x.numel(); ++k) x[k] = static_cast<float>((k * 7) % 30) * 0.05f - 0.75f;
  StepMaxCache cache;
  testing::GradcheckCase c{.name = "max over steps",
                           .inputs = {&x},
                           .forward = [&] { return max_over_steps_forward(x, &cache); },
                           .backward =
                               [&](const Tensor& dy) {
                                 Tensor dx;
                                 max_over_steps_backward(dy, cache, dx);
                                 return std::vector<Tensor>{dx};
                               }};
  EXPECT_TRUE(testing::check_gradients(c));
}

// The phase-I trainer's own model (core/model/gftm_pretraining.h): its forward and backward are
// the two halves of the step that training runs.
struct PretrainingModel {
  ParameterStore store;
  Rng rng{11};
  GftmPretrainingModel model{store, {.hidden = 4, .future_steps = 6}, rng};
};

TEST(GftmGradcheck, PretrainingStepEveryParameter) {
  PretrainingModel m;
  Tensor history = testing::random_tensor({3, 7, 5}, 7);
  const Tensor future = testing::random_tensor({3, 6, 3}, 8, -2.0f, 2.0f);
  testing::GradcheckCase c{.name = "GFTM + head + L_Plan",
                           .inputs = {&history},
                           .store = &m.store,
                           .forward = [&] { return scalar(m.model.forward(history, future)); },
                           .backward =
                               [&](const Tensor& dy) {
                                 m.model.backward(dy[0]);
                                 return std::vector<Tensor>{Tensor()};  // the history is data
                               }};
  EXPECT_TRUE(testing::check_gradients(c));
}

TEST(GftmFrozen, DoesNoBackwardWork) {
  PretrainingModel m;
  EXPECT_EQ(m.store.set_frozen("gftm", true), 4 + 4 + 2);  // LSTM, GRU, fusion
  int gftm_ready = 0;
  m.store.set_gradient_ready_callback([&](int id) { gftm_ready += name_is_under(m.store.info(id).name, "gftm"); });
  const Tensor history = testing::random_tensor({3, 7, 5}, 7);
  const Tensor future = testing::random_tensor({3, 6, 3}, 8);
  m.model.forward_backward(history, future);
  EXPECT_EQ(m.model.gftm().lstm().backward_time_steps(), 0);
  EXPECT_EQ(m.model.gftm().gru().backward_time_steps(), 0);
  EXPECT_EQ(gftm_ready, 0);
  for (const ParameterInfo& info : m.store.infos()) {
    const float magnitude = m.store.find(info.name).grad_vector().cwiseAbs().sum();
    if (info.frozen) EXPECT_EQ(magnitude, 0.0f) << info.name;
    else EXPECT_GT(magnitude, 0.0f) << info.name << " (the head still trains)";
  }
  // Unfrozen, the same step back-propagates all 7 steps through both branches.
  m.store.set_frozen("gftm", false);
  m.model.forward_backward(history, future);
  EXPECT_EQ(m.model.gftm().lstm().backward_time_steps(), 7);
  EXPECT_EQ(m.model.gftm().gru().backward_time_steps(), 7);
}

TEST(GftmShapes, BadHistoryNamesTheModule) {
  PretrainingModel m;
  try {
    m.model.gftm().forward(Tensor({2, 20, 3}), nullptr);
    FAIL() << "expected a shape error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gftm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(2, 20, 3)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up
