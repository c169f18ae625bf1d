// The GFTM pre-training step: it learns (L_Plan falls under AdamW on a fixed batch) and a
// non-finite loss is reported with its step instead of being propagated into the gradients.
#include "core/adamw.h"
#include "core/gftm_pretraining.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

#include <limits>

namespace up {
namespace {

TEST(GftmPretraining, LossFallsUnderAdamW) {
  ParameterStore store;
  Rng rng(3);
  const GftmConfig config{.hidden = 16};
  GftmPretrainingModel model(store, config, rng);
  AdamW adamw(store, {.lr = 1e-2f});
  const Tensor history = testing::random_tensor({8, 20, 5}, 1);
  const Tensor future = testing::random_tensor({8, 80, 3}, 2, -0.5f, 0.5f);
  float first = 0.0f, last = 0.0f;
  for (int step = 0; step < 40; ++step) {
    store.zero_grad();
    last = model.forward_backward(history, future, step);
    if (step == 0) first = last;
    adamw.step();
  }
  EXPECT_LT(last, 0.5f * first) << "first " << first << ", last " << last;
}

TEST(GftmPretraining, NonFiniteLossNamesTheStepAndLeavesGradientsAlone) {
  ParameterStore store;
  Rng rng(3);
  GftmPretrainingModel model(store, {.hidden = 4}, rng);
  Tensor history = testing::random_tensor({2, 20, 5}, 1);
  history[7] = std::numeric_limits<float>::quiet_NaN();
  const Tensor future = testing::random_tensor({2, 80, 3}, 2);
  try {
    model.forward_backward(history, future, 42);
    FAIL() << "expected a non-finite loss error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("step 42"), std::string::npos) << e.what();
  }
  for (float g : store.grads()) EXPECT_EQ(g, 0.0f);
}

TEST(GftmPretraining, StepFlopsCountTheRecurrentGemms) {
  // Recurrent part at B = 1, T = 1, I = 5, H = 1: LSTM 2·4·(5+1) + 2·4·(2+5) = 104, GRU 78;
  // linear part 3·2·(2 + 2 + 2·240) = 2904.
  EXPECT_DOUBLE_EQ(gftm_step_flops({.hidden = 1}, 1, 1), 104.0 + 78.0 + 2904.0);
}

}  // namespace
}  // namespace up
