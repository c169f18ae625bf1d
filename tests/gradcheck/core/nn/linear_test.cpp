#include "core/nn/linear.h"

#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

TEST(LinearGradcheck, InputWeightAndBias) {
  ParameterStore store;
  Rng rng(7);
  Linear linear(store, "fc", {.in_features = 5, .out_features = 3, .bias = true}, rng);
  Tensor x = testing::random_tensor({2, 4, 5}, 11);
  LinearCache cache;
  testing::GradcheckCase c{
      .name = "Linear",
      .inputs = {&x},
      .store = &store,
      .forward = [&] { return linear.forward(x, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{linear.backward(dy, cache, true)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
}

TEST(LinearGradcheck, CatchesAWrongGradient) {
  // The checker itself must fail when backward is wrong: flip the sign of dx.
  ParameterStore store;
  Rng rng(7);
  Linear linear(store, "fc", {.in_features = 4, .out_features = 2}, rng);
  store.set_frozen("fc", true);
  Tensor x = testing::random_tensor({3, 4}, 5);
  LinearCache cache;
  testing::GradcheckCase c{.name = "Linear (sign flipped)",
                           .inputs = {&x},
                           .store = &store,
                           .forward = [&] { return linear.forward(x, &cache); },
                           .backward =
                               [&](const Tensor& dy) {
                                 Tensor dx = linear.backward(dy, cache, true);
                                 for (int64_t i = 0; i < dx.numel(); ++i) dx[i] = -dx[i];
                                 return std::vector<Tensor>{dx};
                               }};
  EXPECT_FALSE(testing::check_gradients(c));
}

TEST(LinearFrozen, DoesNoWeightGradientWork) {
  ParameterStore store;
  Rng rng(3);
  Linear linear(store, "gftm.fusion", {.in_features = 4, .out_features = 2}, rng);
  EXPECT_EQ(store.set_frozen("gftm", true), 2);
  int ready_calls = 0;
  store.set_gradient_ready_callback([&](int) { ++ready_calls; });
  Tensor x = testing::random_tensor({3, 4}, 5);
  LinearCache cache;
  Tensor y = linear.forward(x, &cache);
  Tensor dy(y.shape(), 1.0f);
  EXPECT_TRUE(linear.backward(dy, cache, false).empty());
  for (float g : store.grads()) EXPECT_EQ(g, 0.0f);
  EXPECT_EQ(ready_calls, 0);
}

TEST(LinearShapes, MismatchNamesLayerAndShapes) {
  ParameterStore store;
  Rng rng(3);
  Linear linear(store, "planner.fc", {.in_features = 4, .out_features = 2}, rng);
  Tensor x({3, 5});
  try {
    linear.forward(x, nullptr);
    FAIL() << "expected a shape error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("planner.fc"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("(3, 5)"), std::string::npos);
  }
}

}  // namespace
}  // namespace up
