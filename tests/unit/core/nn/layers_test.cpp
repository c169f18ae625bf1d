// Behaviour of the layers that gradchecks and parity do not pin down: dropout reproducibility and
// statistics, the defined fully-masked attention row, frozen modules, closed forms of the GMM
// loss, and bad input (shape errors naming the layer and both shapes, bad indices).
#include "core/model/gmm_loss.h"
#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/embedding.h"
#include "core/nn/layer_norm.h"
#include "core/nn/multihead_attention.h"
#include "core/nn/pooling.h"
#include "core/nn/transformer_encoder_layer.h"
#include "core/tensor/allocation_policy.h"
#include "core/tensor/tensor_ops.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace up {
namespace {

using testing::random_tensor;

// Runs f, which must throw E; returns the message.
template <typename E, typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// ---------------------------------------------------------------------------------------------
// Dropout
// ---------------------------------------------------------------------------------------------

TEST(Dropout, SameSeedAndStepGiveTheSameMask) {
  Dropout dropout("encoder.dropout", {.p = 0.5f});
  const Tensor x = Tensor({1000}, 1.0f);
  const DropoutStep step{.seed = 7, .step = 42, .training = true};
  EXPECT_EQ(dropout.forward(x, step, nullptr).values(), dropout.forward(x, step, nullptr).values());
  // A second layer object with the same name (a restored model) reproduces it too.
  Dropout restored("encoder.dropout", {.p = 0.5f});
  EXPECT_EQ(dropout.forward(x, step, nullptr).values(), restored.forward(x, step, nullptr).values());
}

TEST(Dropout, StepLayerNameAndInvocationChangeTheMask) {
  Dropout a("encoder.dropout", {.p = 0.5f}), b("decoder.dropout", {.p = 0.5f});
  const Tensor x = Tensor({1000}, 1.0f);
  const DropoutStep step{.seed = 7, .step = 42, .training = true};
  DropoutStep next = step;
  next.step = 43;
  const auto base = a.forward(x, step, nullptr).values();
  EXPECT_NE(base, a.forward(x, next, nullptr).values());
  EXPECT_NE(base, b.forward(x, step, nullptr).values());
  DropoutStep second_call = step;
  second_call.invocation = 1;
  EXPECT_NE(base, a.forward(x, second_call, nullptr).values());
}

TEST(Dropout, KeepsOneMinusPAndScalesTheSurvivors) {
  const float p = 0.3f;
  Dropout dropout("d", {.p = p});
  const int64_t n = 200000;
  const Tensor y = dropout.forward(Tensor({n}, 1.0f), {.seed = 1, .step = 0, .training = true}, nullptr);
  int64_t kept = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (y[i] != 0.0f) {
      ++kept;
      EXPECT_FLOAT_EQ(y[i], 1.0f / (1.0f - p));
    }
  }
  // Binomial(n, 0.7): sd = sqrt(n p (1 - p)) ≈ 205; allow 5 sd.
  EXPECT_NEAR(static_cast<double>(kept), 0.7 * n, 5.0 * std::sqrt(n * p * (1.0 - p)));
}

TEST(Dropout, AnElementsDrawDoesNotDependOnTheTensorSize) {
  // 1000 = 31 whole blocks of 32 + a partial block of 8; 1003 ends in a partial block of 11.
  Dropout dropout("d", {.p = 0.5f});
  const DropoutStep step{.seed = 3, .step = 9, .training = true};
  const Tensor short_y = dropout.forward(Tensor({1000}, 1.0f), step, nullptr);
  const Tensor long_y = dropout.forward(Tensor({1003}, 1.0f), step, nullptr);
  int64_t kept_in_tail = 0;
  for (int64_t i = 0; i < 1000; ++i) ASSERT_EQ(short_y[i], long_y[i]) << "element " << i;
  for (int64_t i = 992; i < 1003; ++i) kept_in_tail += long_y[i] != 0.0f;
  EXPECT_GT(kept_in_tail, 0);  // the partial block draws real bits (P(all 11 equal) = 2^-10)
  EXPECT_LT(kept_in_tail, 11);
}

TEST(Dropout, EvaluationIsTheIdentity) {
  Dropout dropout("d", {.p = 0.9f});
  const Tensor x = random_tensor({4, 5}, 3);
  DropoutCache cache;
  EXPECT_EQ(dropout.forward(x, {.seed = 1, .step = 5, .training = false}, &cache).values(), x.values());
  EXPECT_EQ(dropout.backward(x, cache).values(), x.values());
}

TEST(Dropout, RejectsAProbabilityOutsideZeroOne) {
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([] { Dropout("enc.drop", {.p = 1.5f}); }), "enc.drop"));
}

// ---------------------------------------------------------------------------------------------
// Attention
// ---------------------------------------------------------------------------------------------

TEST(MultiheadAttention, FullyMaskedElementOutputsTheBiasAndPassesNoGradient) {
  ParameterStore store;
  Rng rng(1);
  MultiheadAttention attention(store, "attn", {.embed_dim = 4, .num_heads = 2}, rng);
  Tensor bias = random_tensor({4}, 2);
  std::copy(bias.data(), bias.data() + bias.numel(), store.find("attn.out_proj.bias").value());
  const Tensor x = random_tensor({2, 3, 4}, 3);
  Mask mask({2, 3});
  for (int64_t s = 3; s < 6; ++s) mask.set(s, true);  // batch 1: every key ignored
  MultiheadAttentionCache cache;
  const Tensor y = attention.forward(x, x, x, mask, {}, &cache);
  ASSERT_TRUE(y.all_finite());
  for (int64_t l = 0; l < 3; ++l)
    for (int64_t d = 0; d < 4; ++d) EXPECT_FLOAT_EQ(y.at({1, l, d}), bias[d]);
  const MultiheadAttentionGrads grads = attention.backward(Tensor(y.shape(), 1.0f), cache, true);
  for (const Tensor* g : {&grads.query, &grads.key, &grads.value}) {
    ASSERT_TRUE(g->all_finite());
    for (int64_t i = 12; i < 24; ++i) EXPECT_EQ((*g)[i], 0.0f) << "batch 1 element " << i - 12;
  }
}

TEST(MultiheadAttention, FrozenWithoutInputGradsDoesNoWork) {
  ParameterStore store;
  Rng rng(1);
  MultiheadAttention attention(store, "gftm.attn", {.embed_dim = 4, .num_heads = 1}, rng);
  store.set_frozen("gftm", true);
  int ready_calls = 0;
  store.set_gradient_ready_callback([&](int) { ++ready_calls; });
  const Tensor x = random_tensor({1, 2, 4}, 3);
  MultiheadAttentionCache cache;
  const Tensor y = attention.forward(x, x, x, Mask(), {}, &cache);
  const MultiheadAttentionGrads grads = attention.backward(Tensor(y.shape(), 1.0f), cache, false);
  EXPECT_TRUE(grads.query.empty() && grads.key.empty() && grads.value.empty());
  for (float g : store.grads()) EXPECT_EQ(g, 0.0f);
  EXPECT_EQ(ready_calls, 0);
}

TEST(TransformerEncoderLayer, FrozenWithoutInputGradsReturnsAtOnce) {
  ParameterStore store;
  Rng rng(1);
  TransformerEncoderLayer layer(store, "gftm.enc", {.d_model = 4, .num_heads = 2, .dim_feedforward = 8}, rng);
  store.set_frozen("gftm", true);
  const Tensor x = random_tensor({1, 3, 4}, 3);
  TransformerEncoderLayerCache cache;
  layer.forward(x, Mask(), {}, &cache);
  // A wrongly shaped dy would throw if any backward work were attempted.
  EXPECT_TRUE(layer.backward(Tensor({7}), cache, false).empty());
  for (float g : store.grads()) EXPECT_EQ(g, 0.0f);
  EXPECT_THROW(layer.backward(Tensor({7}), cache, true), std::invalid_argument);
}

TEST(MultiheadAttention, ReportsEveryTrainableParameterReady) {
  ParameterStore store;
  Rng rng(1);
  TransformerEncoderLayer layer(store, "enc", {.d_model = 4, .num_heads = 2, .dim_feedforward = 8}, rng);
  std::vector<int> ready;
  store.set_gradient_ready_callback([&](int id) { ready.push_back(id); });
  const Tensor x = random_tensor({1, 3, 4}, 3);
  TransformerEncoderLayerCache cache;
  const Tensor y = layer.forward(x, Mask(), {}, &cache);
  layer.backward(Tensor(y.shape(), 1.0f), cache, true);
  std::sort(ready.begin(), ready.end());
  std::vector<int> all(static_cast<size_t>(store.count()));
  for (int i = 0; i < store.count(); ++i) all[static_cast<size_t>(i)] = i;
  EXPECT_EQ(ready, all) << "each parameter exactly once";
}

TEST(MultiheadAttention, ParameterNamesAreTorchStateDictNames) {
  ParameterStore store;
  Rng rng(1);
  TransformerEncoderLayer layer(store, "encoder.layers.0", {.d_model = 8, .num_heads = 2, .dim_feedforward = 16}, rng);
  std::vector<std::string> names;
  for (const ParameterInfo& info : store.infos()) names.push_back(info.name);
  const std::string p = "encoder.layers.0.";
  EXPECT_EQ(names,
            (std::vector<std::string>{
                p + "self_attn.in_proj_weight", p + "self_attn.in_proj_bias", p + "self_attn.out_proj.weight",
                p + "self_attn.out_proj.bias", p + "linear1.weight", p + "linear1.bias", p + "linear2.weight",
                p + "linear2.bias", p + "norm1.weight", p + "norm1.bias", p + "norm2.weight", p + "norm2.bias"}));
}

TEST(MultiheadAttention, ShapeErrorsNameTheLayerAndBothShapes) {
  ParameterStore store;
  Rng rng(1);
  MultiheadAttention attention(store, "decoder.cross_attn", {.embed_dim = 4, .num_heads = 2}, rng);
  const Tensor query({2, 3, 4}), key({2, 5, 4}), wrong_key({2, 5, 6});
  std::string what =
      message_of<std::invalid_argument>([&] { attention.forward(query, wrong_key, wrong_key, Mask(), {}, nullptr); });
  EXPECT_TRUE(contains(what, "decoder.cross_attn")) << what;
  EXPECT_TRUE(contains(what, "(2, 5, 6)")) << what;
  EXPECT_TRUE(contains(what, "(2, -1, 4)")) << what;
  what = message_of<std::invalid_argument>([&] { attention.forward(query, key, key, Mask({2, 4}), {}, nullptr); });
  EXPECT_TRUE(contains(what, "key_padding_mask") && contains(what, "(2, 5)") && contains(what, "(2, 4)")) << what;
  EXPECT_THROW(MultiheadAttention(store, "bad", {.embed_dim = 5, .num_heads = 2}, rng), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Other layers
// ---------------------------------------------------------------------------------------------

TEST(LayerNorm, ShapeErrorNamesTheLayer) {
  ParameterStore store;
  LayerNorm norm(store, "encoder.norm1", {.features = 8});
  const std::string what = message_of<std::invalid_argument>([&] { norm.forward(Tensor({2, 7}), nullptr); });
  EXPECT_TRUE(contains(what, "encoder.norm1") && contains(what, "(2, 7)")) << what;
}

TEST(Embedding, OutOfRangeIndexNamesTheLayerAndPosition) {
  ParameterStore store;
  Rng rng(1);
  Embedding embedding(store, "agent_emb", {.num_embeddings = 11, .dim = 4}, rng);
  const std::string what = message_of<std::out_of_range>([&] { embedding.forward({0, 11}, {2}, nullptr); });
  EXPECT_TRUE(contains(what, "agent_emb") && contains(what, "index 11") && contains(what, "position 1")) << what;
}

TEST(Pooling, FullyMaskedRowIsZeroAndGetsNoGradient) {
  const Tensor x = random_tensor({2, 3, 2}, 5);
  Mask mask({2, 3});
  for (int64_t i = 3; i < 6; ++i) mask.set(i, true);
  MaxPoolCache max_cache;
  MeanPoolCache mean_cache;
  const Tensor max = max_pool_forward(x, 1, mask, &max_cache);
  const Tensor mean = mean_pool_forward(x, 1, mask, &mean_cache);
  for (int64_t i = 2; i < 4; ++i) {
    EXPECT_EQ(max[i], 0.0f);
    EXPECT_EQ(mean[i], 0.0f);
  }
  const Tensor dmax = max_pool_backward(Tensor(max.shape(), 1.0f), max_cache);
  const Tensor dmean = mean_pool_backward(Tensor(mean.shape(), 1.0f), mean_cache);
  for (int64_t i = 6; i < 12; ++i) {
    EXPECT_EQ(dmax[i], 0.0f);
    EXPECT_EQ(dmean[i], 0.0f);
  }
}

TEST(TensorOps, BadAxesAndRangesAreClearErrors) {
  const Tensor x({2, 3});
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([&] { slice(x, 2, 0, 1); }), "(2, 3)"));
  EXPECT_TRUE(contains(message_of<std::out_of_range>([&] { slice(x, 1, 1, 4); }), "[1, 4)"));
  const Tensor y({2, 4});
  const std::string what = message_of<std::invalid_argument>([&] { concat({&x, &y}, 0); });
  EXPECT_TRUE(contains(what, "part 1") && contains(what, "(2, 4)")) << what;
  EXPECT_TRUE(contains(message_of<std::out_of_range>([&] { gather(x, 1, {0, 3}); }), "index 3"));
}

TEST(Activations, ClosedFormValues) {
  const Tensor x({3}, {-1.0f, 0.0f, 2.0f});
  const Tensor gelu = activation_forward(Activation::kGelu, x, nullptr);
  EXPECT_NEAR(gelu[0], -0.158655254f, 1e-6f);  // -Φ(-1)
  EXPECT_EQ(gelu[1], 0.0f);
  EXPECT_NEAR(gelu[2], 1.954499736f, 1e-6f);  // 2Φ(2)
  const Tensor elu = activation_forward(Activation::kElu, x, nullptr);
  EXPECT_NEAR(elu[0], std::exp(-1.0f) - 1.0f, 1e-7f);
  EXPECT_EQ(elu[2], 2.0f);
}

// ---------------------------------------------------------------------------------------------
// GMM loss
// ---------------------------------------------------------------------------------------------

TEST(GmmLoss, ClosedFormForAPerfectModeAndUniformScores) {
  const int64_t modes = 3, steps = 2;
  Tensor gmm({1, 1, modes, steps, 4});
  Tensor gt({1, 1, steps, 2}, {1.0f, 2.0f, 3.0f, 4.0f});
  for (int64_t m = 0; m < modes; ++m)
    for (int64_t t = 0; t < steps; ++t) {
      const float offset = m == 1 ? 0.0f : 5.0f;  // mode 1 is exact
      gmm.at({0, 0, m, t, 0}) = gt.at({0, 0, t, 0}) + offset;
      gmm.at({0, 0, m, t, 1}) = gt.at({0, 0, t, 1});
    }
  const GmmLossResult r = gmm_loss_forward(gmm, Tensor({1, 1, modes}), gt, {}, nullptr);
  EXPECT_EQ(r.best_mode, std::vector<int64_t>{1});
  EXPECT_FLOAT_EQ(r.gmm_nll, 0.0f);                // d = 0, log sigma = 0
  EXPECT_NEAR(r.score_ce, std::log(3.0f), 1e-6f);  // uniform logits: CE = log M
  EXPECT_FLOAT_EQ(r.loss, r.gmm_nll + r.score_ce);
}

TEST(GmmLoss, ClampsLogSigmaAndMasksScoresWhenFirstGroundTruthXIsZero) {
  Tensor gmm({1, 1, 1, 1, 4}, {0.0f, 0.0f, 5.0f, -5.0f});  // clamped to +2 and -2
  Tensor gt({1, 1, 1, 2}, {0.0f, 1.0f});                   // x = 0 at the first step: no score loss
  GmmLossCache cache;
  const GmmLossResult r = gmm_loss_forward(gmm, Tensor({1, 1, 1}), gt, {}, &cache);
  // s_x = 2, s_y = -2, d = (0, 1): 2 − 2 + ½ (0 + e^{4})
  EXPECT_NEAR(r.gmm_nll, 0.5f * std::exp(4.0f), 1e-4f);
  EXPECT_EQ(r.score_ce, 0.0f);
  const GmmLossGrads g = gmm_loss_backward(1.0f, cache);
  EXPECT_EQ(g.gmm[2], 0.0f);  // outside the clamp: no gradient
  EXPECT_EQ(g.gmm[3], 0.0f);
  EXPECT_EQ(g.scores[0], 0.0f);
}

TEST(GmmLoss, ShapeErrorsNameTheArgument) {
  const std::string what = message_of<std::invalid_argument>([] {
    gmm_loss_forward(Tensor({2, 3, 6, 80, 4}), Tensor({2, 3, 5}), Tensor({2, 3, 80, 3}), {}, nullptr);
  });
  EXPECT_TRUE(contains(what, "gmm_loss") && contains(what, "scores") && contains(what, "(2, 3, 5)")) << what;
}

TEST(AllocationPolicy, GlibcAcceptsTheSettings) {
#if defined(__GLIBC__)
  EXPECT_TRUE(keep_freed_memory_for_reuse());
#else
  EXPECT_FALSE(keep_freed_memory_for_reuse());
#endif
}

}  // namespace
}  // namespace up
