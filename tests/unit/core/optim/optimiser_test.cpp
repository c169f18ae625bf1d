// AdamW, MultiStepLR and gradient clipping: closed forms and the store contract (frozen ranges
// untouched, non-finite gradients reported by name). PyTorch parity is in tests/parity.
#include "core/optim/adamw.h"
#include "core/optim/gradient_clipping.h"
#include "core/optim/lr_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace up {
namespace {

TEST(AdamW, FirstStepIsSignTimesLrAfterDecay) {
  // Step 1: m̂ = g, v̂ = g², so θ ← θ(1 − lr λ) − lr · g / (|g| + ε) ≈ θ(1 − lr λ) − lr · sign(g).
  ParameterStore store;
  ParamRef p = store.declare("w", {3});
  p.value_vector() << 1.0f, -2.0f, 0.5f;
  p.grad_vector() << 0.3f, -4.0f, 1e-3f;
  AdamW adamw(store, {.lr = 0.1f, .weight_decay = 0.5f});
  adamw.step();
  const float expected[3] = {1.0f * 0.95f - 0.1f, -2.0f * 0.95f + 0.1f, 0.5f * 0.95f - 0.1f};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p.value()[k], expected[k], 1e-5f) << k;
  EXPECT_EQ(adamw.steps_taken(), 1);
}

TEST(AdamW, SkipsFrozenParametersAndTheirMoments) {
  ParameterStore store;
  ParamRef trainable = store.declare("head.weight", {2, 2});
  ParamRef frozen = store.declare("gftm.lstm.weight_ih_l0", {4});
  ParamRef after = store.declare("head.bias", {2});
  for (float& v : store.values()) v = 1.0f;
  for (float& g : store.grads()) g = 0.5f;
  store.set_frozen("gftm", true);
  AdamW adamw(store, {});
  adamw.step(0.01f);
  for (float v : frozen.value_vector()) EXPECT_EQ(v, 1.0f);
  for (int64_t k = frozen.info().offset; k < frozen.info().offset + 4; ++k) {
    EXPECT_EQ(adamw.exp_avg()[static_cast<size_t>(k)], 0.0f);
    EXPECT_EQ(adamw.exp_avg_sq()[static_cast<size_t>(k)], 0.0f);
  }
  for (const ParamRef& r : {trainable, after})
    for (float v : r.value_vector()) EXPECT_LT(v, 1.0f);
  const std::vector<ElementRange> ranges = trainable_ranges(store);
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0].begin, 0);
  EXPECT_EQ(ranges[0].end, 4);
  EXPECT_EQ(ranges[1].begin, 8);
  EXPECT_EQ(ranges[1].end, 10);
}

TEST(AdamW, RejectsAStoreThatGrew) {
  ParameterStore store;
  store.declare("a", {2});
  AdamW adamw(store, {});
  store.declare("b", {2});
  EXPECT_THROW(adamw.step(), std::logic_error);
}

TEST(MultiStepLr, DecaysAtEachMilestone) {
  const MultiStepLr schedule(2e-3f, {30, 10, 10}, 0.5f);  // unsorted, 10 repeated: counts twice
  EXPECT_FLOAT_EQ(schedule.lr_at(0), 2e-3f);
  EXPECT_FLOAT_EQ(schedule.lr_at(9), 2e-3f);
  EXPECT_FLOAT_EQ(schedule.lr_at(10), 5e-4f);
  EXPECT_FLOAT_EQ(schedule.lr_at(29), 5e-4f);
  EXPECT_FLOAT_EQ(schedule.lr_at(30), 2.5e-4f);
  EXPECT_FLOAT_EQ(schedule.lr_at(1000), 2.5e-4f);
}

TEST(ClipGradNorm, ScalesOnlyAboveTheLimit) {
  ParameterStore store;
  ParamRef p = store.declare("w", {2});
  ParamRef frozen = store.declare("frozen.w", {1});
  store.set_frozen("frozen", true);
  p.grad_vector() << 3.0f, 4.0f;
  frozen.grad()[0] = 100.0f;  // not part of the norm
  EXPECT_NEAR(clip_grad_norm(store, 10.0), 5.0, 1e-9);
  EXPECT_EQ(p.grad()[0], 3.0f);  // below the limit: untouched
  EXPECT_NEAR(clip_grad_norm(store, 1.0), 5.0, 1e-9);
  EXPECT_NEAR(p.grad()[0], 0.6f, 1e-6f);
  EXPECT_NEAR(p.grad()[1], 0.8f, 1e-6f);
  EXPECT_EQ(frozen.grad()[0], 100.0f);
}

TEST(ClipGradNorm, NonFiniteGradientNamesTheParameter) {
  ParameterStore store;
  store.declare("ok", {2});
  ParamRef bad = store.declare("gftm.fusion.weight", {2});
  bad.grad()[1] = std::numeric_limits<float>::quiet_NaN();
  try {
    clip_grad_norm(store, 1.0);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gftm.fusion.weight"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up
