// The GFTM pre-training step: it learns (L_Plan falls under AdamW on a fixed batch) and a
// non-finite loss is reported with its step instead of being propagated into the gradients.
#include "core/model/gftm_pretraining.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/optim/adamw.h"
#include "tests/common/gradcheck.h"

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

TEST(GftmPretraining, ThreadedStepEqualsTheOneModelStep) {
  // Same seed, same batch (7 samples over 3 uneven shards): loss and every gradient must agree
  // with the single-model step up to float rounding.
  const GftmConfig config{.hidden = 6};
  const Tensor history = testing::random_tensor({7, 20, 5}, 1);
  const Tensor future = testing::random_tensor({7, 80, 3}, 2, -2.0f, 2.0f);
  ParameterStore one_store, threaded_store;
  Rng one_rng(5), threaded_rng(5);
  GftmPretrainingModel one(one_store, config, one_rng);
  ThreadedGftmPretraining threaded(threaded_store, config, threaded_rng, 3);
  const float one_loss = one.forward_backward(history, future, 0);
  const float threaded_loss = threaded.forward_backward(history, future, 0);
  EXPECT_NEAR(threaded_loss, one_loss, 1e-6f * std::abs(one_loss));
  double worst = 0.0, scale = 0.0;
  for (int64_t k = 0; k < one_store.numel(); ++k) {
    worst = std::max(worst, static_cast<double>(std::abs(one_store.grads()[k] - threaded_store.grads()[k])));
    scale = std::max(scale, static_cast<double>(std::abs(one_store.grads()[k])));
  }
  EXPECT_LT(worst, 1e-5 * scale);
  EXPECT_GT(scale, 0.0);
}

TEST(GftmPretraining, ThreadedStepReportsAShardsNonFiniteLoss) {
  ParameterStore store;
  Rng rng(3);
  ThreadedGftmPretraining model(store, {.hidden = 4}, rng, 2);
  Tensor history = testing::random_tensor({4, 20, 5}, 1);
  history[history.numel() - 1] = std::numeric_limits<float>::quiet_NaN();  // in the second shard
  EXPECT_THROW(model.forward_backward(history, testing::random_tensor({4, 80, 3}, 2), 3), std::runtime_error);
}

}  // namespace
}  // namespace up
