// Finite-difference gradient checks of the parameter-free layers and the small parametrised ones:
// activations, softmax, log-softmax, LayerNorm, Dropout, Embedding, pooling, concat/slice/gather.
#include "core/nn/activations.h"
#include "core/nn/dropout.h"
#include "core/nn/embedding.h"
#include "core/nn/layer_norm.h"
#include "core/nn/pooling.h"
#include "core/nn/softmax.h"
#include "core/tensor/tensor_ops.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

using testing::check_gradients;
using testing::GradcheckCase;
using testing::random_tensor;

// Keeps values at least `gap` away from zero, so a finite difference never straddles a kink.
Tensor away_from_zero(Tensor t, float gap) {
  for (int64_t i = 0; i < t.numel(); ++i) t[i] += t[i] >= 0.0f ? gap : -gap;
  return t;
}

class ActivationGradcheck : public ::testing::TestWithParam<Activation> {};

TEST_P(ActivationGradcheck, Input) {
  const Activation kind = GetParam();
  Tensor x = away_from_zero(random_tensor({3, 7}, 21, -3.0f, 3.0f), 0.01f);
  ActivationCache cache;
  GradcheckCase c{
      .name = std::string(activation_name(kind)),
      .inputs = {&x},
      .forward = [&] { return activation_forward(kind, x, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{activation_backward(kind, dy, cache)}; }};
  EXPECT_TRUE(check_gradients(c));
}

INSTANTIATE_TEST_SUITE_P(All, ActivationGradcheck,
                         ::testing::Values(Activation::kRelu, Activation::kGelu, Activation::kElu, Activation::kSigmoid,
                                           Activation::kTanh),
                         [](const auto& info) { return std::string(activation_name(info.param)); });

TEST(SoftmaxGradcheck, SoftmaxAndLogSoftmax) {
  for (const bool log : {false, true}) {
    Tensor x = random_tensor({2, 3, 5}, 4, -2.0f, 2.0f);
    SoftmaxCache cache;
    GradcheckCase c{
        .name = log ? "log_softmax" : "softmax",
        .inputs = {&x},
        .forward = [&] { return log ? log_softmax_forward(x, &cache) : softmax_forward(x, &cache); },
        .backward =
            [&](const Tensor& dy) {
              return std::vector<Tensor>{log ? log_softmax_backward(dy, cache) : softmax_backward(dy, cache)};
            }};
    EXPECT_TRUE(check_gradients(c));
  }
}

TEST(LayerNormGradcheck, InputWeightAndBias) {
  ParameterStore store;
  LayerNorm norm(store, "norm", {.features = 6});
  // Non-trivial affine parameters, so a missing weight term in dx is visible.
  Tensor w = random_tensor({6}, 8, 0.5f, 1.5f), b = random_tensor({6}, 9);
  std::copy(w.data(), w.data() + w.numel(), store.find("norm.weight").value());
  std::copy(b.data(), b.data() + b.numel(), store.find("norm.bias").value());
  Tensor x = random_tensor({2, 3, 6}, 10, -2.0f, 2.0f);
  LayerNormCache cache;
  GradcheckCase c{.name = "LayerNorm",
                  .inputs = {&x},
                  .store = &store,
                  .forward = [&] { return norm.forward(x, &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{norm.backward(dy, cache, true)}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(DropoutGradcheck, TrainingMaskIsTheSameInBackward) {
  Dropout dropout("encoder.dropout", {.p = 0.4f});
  const DropoutStep step{.seed = 3, .step = 17, .training = true};
  Tensor x = random_tensor({5, 8}, 12);
  DropoutCache cache;
  GradcheckCase c{.name = "Dropout",
                  .inputs = {&x},
                  .forward = [&] { return dropout.forward(x, step, &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{dropout.backward(dy, cache)}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(EmbeddingGradcheck, WeightWithRepeatedIndices) {
  ParameterStore store;
  Rng rng(2);
  Embedding embedding(store, "mode_emb", {.num_embeddings = 5, .dim = 3}, rng);
  const std::vector<int64_t> indices = {0, 3, 3, 1, 4, 3};  // 3 repeats: gradients must add
  EmbeddingCache cache;
  GradcheckCase c{.name = "Embedding",
                  .inputs = {},
                  .store = &store,
                  .forward =
                      [&] {
                        return embedding.forward(indices, {2, 3}, &cache);
                      },
                  .backward =
                      [&](const Tensor& dy) {
                        embedding.backward(dy, cache);
                        return std::vector<Tensor>{};
                      }};
  EXPECT_TRUE(check_gradients(c));
}

Mask some_ignored(Shape shape, std::vector<int64_t> ignored) {
  Mask mask(std::move(shape));
  for (int64_t i : ignored) mask.set(i, true);
  return mask;
}

TEST(PoolingGradcheck, MaxOverMiddleAxisWithMask) {
  Tensor x = random_tensor({2, 5, 3}, 14);
  // Row 1 is fully masked: output 0, no gradient.
  const Mask mask = some_ignored({2, 5}, {1, 3, 5, 6, 7, 8, 9});
  MaxPoolCache cache;
  GradcheckCase c{.name = "max_pool",
                  .inputs = {&x},
                  .forward = [&] { return max_pool_forward(x, 1, mask, &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{max_pool_backward(dy, cache)}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(PoolingGradcheck, MaxOverLastAxisUnmasked) {
  Tensor x = random_tensor({3, 4, 6}, 15);
  MaxPoolCache cache;
  GradcheckCase c{.name = "max_pool last axis",
                  .inputs = {&x},
                  .forward = [&] { return max_pool_forward(x, -1, Mask(), &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{max_pool_backward(dy, cache)}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(PoolingGradcheck, MeanWithMask) {
  Tensor x = random_tensor({2, 4, 3}, 16);
  const Mask mask = some_ignored({2, 4}, {0, 2, 4, 5, 6, 7});
  MeanPoolCache cache;
  GradcheckCase c{.name = "mean_pool",
                  .inputs = {&x},
                  .forward = [&] { return mean_pool_forward(x, 1, mask, &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{mean_pool_backward(dy, cache)}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(TensorOpsGradcheck, ConcatThenSlice) {
  Tensor a = random_tensor({2, 3, 4}, 17), b = random_tensor({2, 1, 4}, 18);
  // y = slice(concat(a, b), axis 1, [1, 4)): both backwards in one chain.
  GradcheckCase c{.name = "concat+slice",
                  .inputs = {&a, &b},
                  .forward =
                      [&] {
                        return slice(concat({&a, &b}, 1), 1, 1, 4);
                      },
                  .backward =
                      [&](const Tensor& dy) {
                        return concat_backward(slice_backward(dy, {2, 4, 4}, 1, 1), {3, 1}, 1);
                      }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(TensorOpsGradcheck, GatherWithRepeatedIndices) {
  Tensor x = random_tensor({2, 4, 3}, 19);
  const std::vector<int64_t> indices = {3, 0, 3, 1, 1, 2};  // (2, 3); repeats accumulate
  GradcheckCase c{
      .name = "gather",
      .inputs = {&x},
      .forward = [&] { return gather(x, 1, indices); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{gather_backward(dy, x.shape(), 1, indices)}; }};
  EXPECT_TRUE(check_gradients(c));
}

}  // namespace
}  // namespace up
