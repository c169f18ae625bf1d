// The GFTM pre-training step that phase I trains with: it learns (L_Plan falls under AdamW on a
// fixed batch), its reused caches leave each step bit-identical to a fresh model's, it starts from
// the whole network's initial GFTM for the same seed, its evaluation sees the training step's
// loss, and a non-finite loss is returned for the data-parallel step to skip.
#include "core/model/gftm_pretraining.h"

#include "core/model/uniplanner_model.h"
#include "core/optim/adamw.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
    last = model.forward_backward(history, future);
    if (step == 0) first = last;
    adamw.step();
  }
  EXPECT_LT(last, 0.5f * first) << "first " << first << ", last " << last;
}

TEST(GftmPretraining, ReusedCachesGiveTheFreshModelsStepBitForBit) {
  // One model steps on batch a, then on b (smaller) and again on a; fresh models of the same seed
  // each step once. Every loss and gradient must be bit-identical.
  const GftmConfig config{.hidden = 6};
  const Tensor history_a = testing::random_tensor({5, 20, 5}, 1), future_a = testing::random_tensor({5, 80, 3}, 2);
  const Tensor history_b = testing::random_tensor({3, 20, 5}, 3), future_b = testing::random_tensor({3, 80, 3}, 4);
  ParameterStore reused_store;
  Rng reused_rng(5);
  GftmPretrainingModel reused(reused_store, config, reused_rng);
  const std::pair<const Tensor*, const Tensor*> batches[] = {
      {&history_a, &future_a}, {&history_b, &future_b}, {&history_a, &future_a}};
  for (const auto& [history, future] : batches) {
    ParameterStore fresh_store;
    Rng fresh_rng(5);
    GftmPretrainingModel fresh(fresh_store, config, fresh_rng);
    reused_store.zero_grad();
    EXPECT_EQ(reused.forward_backward(*history, *future), fresh.forward_backward(*history, *future));
    EXPECT_TRUE(std::equal(reused_store.grads().begin(), reused_store.grads().end(), fresh_store.grads().begin()));
  }
}

TEST(GftmPretraining, StartsFromTheNetworksInitialGftm) {
  // The same seed gives phase I's store exactly the network's gftm.* and gftm_head.* parameters.
  const model::UniPlannerConfig network = model::tiny_config();
  const model::UniPlannerModel whole(network, 9);
  ParameterStore store;
  Rng rng(9);
  const GftmPretrainingModel pretraining(store, model::gftm_config(network), rng);
  ASSERT_GT(store.count(), 0);
  for (const ParameterInfo& info : store.infos()) {
    EXPECT_TRUE(name_is_under(info.name, "gftm") || name_is_under(info.name, "gftm_head")) << info.name;
    const ParameterInfo& same = whole.parameters().infos().at(static_cast<size_t>(&info - store.infos().data()));
    ASSERT_EQ(same.name, info.name);
    ASSERT_EQ(same.shape, info.shape);
    const auto values = store.values().subspan(static_cast<size_t>(info.offset), static_cast<size_t>(info.numel));
    EXPECT_TRUE(std::equal(values.begin(), values.end(), whole.parameters().values().begin() + same.offset))
        << info.name;
  }
}

// Evaluation (no caches, no gradients) sees the same L_Plan as the training step, and reports
// planner figures of the head's prediction with no predictor figures.
TEST(GftmPretraining, EvaluationMatchesTheTrainingStep) {
  ParameterStore store;
  Rng rng(3);
  GftmPretrainingModel model(store, {.hidden = 8}, rng);
  const Tensor history = testing::random_tensor({2, 20, 5}, 1, -0.1f, 0.3f);
  const Tensor future = testing::random_tensor({2, 80, 3}, 2);
  const GftmEvaluation evaluated = model.evaluate(history, future);
  for (float g : store.grads()) ASSERT_EQ(g, 0.0f);
  EXPECT_EQ(evaluated.loss, model.forward_backward(history, future));
  EXPECT_EQ(evaluated.metrics.samples, 2);
  EXPECT_EQ(evaluated.metrics.valid_neighbors, 0);
  EXPECT_GT(evaluated.metrics.planner_ade, 0.0);
  EXPECT_GT(evaluated.metrics.planner_fde, 0.0);
  EXPECT_GE(evaluated.metrics.planner_ahe, 0.0);
}

TEST(GftmPretraining, NonFiniteLossIsReturnedForTheDataParallelStep) {
  // dist::DataParallel::finish_gradients agrees on it with the other ranks and skips (or stops);
  // a throw here would leave them waiting in the gradient sync.
  ParameterStore store;
  Rng rng(3);
  GftmPretrainingModel model(store, {.hidden = 4}, rng);
  Tensor history = testing::random_tensor({2, 20, 5}, 1);
  history[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(model.forward_backward(history, testing::random_tensor({2, 80, 3}, 2))));
}

TEST(GftmPretraining, StepFlopsCountTheRecurrentGemms) {
  // Recurrent part at B = 1, T = 1, I = 5, H = 1: LSTM 2·4·(5+1) + 2·4·(2+5) = 104, GRU 78;
  // linear part 3·2·(2 + 2 + 2·240) = 2904.
  EXPECT_DOUBLE_EQ(gftm_step_flops({.hidden = 1}, 1, 1), 104.0 + 78.0 + 2904.0);
}

}  // namespace
}  // namespace up
