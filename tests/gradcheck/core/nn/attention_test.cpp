// Finite-difference gradient checks of multi-head attention and the Transformer encoder layer,
// with key padding masks (partial and fully masked batch elements) and active dropout.
#include "core/nn/multihead_attention.h"
#include "core/nn/transformer_encoder_layer.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

using testing::check_gradients;
using testing::GradcheckCase;
using testing::random_tensor;

// Gives every bias a non-zero value so that the bias gradients are exercised meaningfully.
void randomise_biases(ParameterStore& store, uint64_t seed) {
  for (const ParameterInfo& info : store.infos())
    if (info.shape.size() == 1 && info.name.find("norm") == std::string::npos) {
      Tensor values = random_tensor(info.shape, seed++, -0.5f, 0.5f);
      std::copy(values.data(), values.data() + values.numel(), store.value(store.find(info.name).id));
    }
}

Tensor sum3(const MultiheadAttentionGrads& g) {
  Tensor total = g.query;
  total.vector() += g.key.vector() + g.value.vector();
  return total;
}

TEST(MultiheadAttentionGradcheck, CrossAttentionWithPaddingMask) {
  ParameterStore store;
  Rng rng(31);
  MultiheadAttention attention(store, "attn", {.embed_dim = 8, .num_heads = 2}, rng);
  randomise_biases(store, 40);
  Tensor query = random_tensor({2, 3, 8}, 32), key = random_tensor({2, 5, 8}, 33), value = random_tensor({2, 5, 8}, 34);
  Mask mask({2, 5});
  mask.set(1, true);  // batch 0 ignores key 1
  mask.set(9, true);  // batch 1 ignores keys 3, 4
  mask.set(8, true);
  MultiheadAttentionCache cache;
  GradcheckCase c{.name = "MultiheadAttention",
                  .inputs = {&query, &key, &value},
                  .store = &store,
                  .forward = [&] { return attention.forward(query, key, value, mask, {}, &cache); },
                  .backward =
                      [&](const Tensor& dy) {
                        MultiheadAttentionGrads g = attention.backward(dy, cache, true);
                        return std::vector<Tensor>{g.query, g.key, g.value};
                      }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(MultiheadAttentionGradcheck, SelfAttentionFullyMaskedElementAndDropout) {
  ParameterStore store;
  Rng rng(35);
  MultiheadAttention attention(store, "attn", {.embed_dim = 6, .num_heads = 3, .dropout = 0.3f}, rng);
  randomise_biases(store, 50);
  Tensor x = random_tensor({3, 4, 6}, 36);
  Mask mask({3, 4});
  for (int64_t s = 4; s < 8; ++s) mask.set(s, true);  // batch 1 fully masked
  mask.set(11, true);
  const DropoutStep step{.seed = 9, .step = 2, .training = true};
  MultiheadAttentionCache cache;
  GradcheckCase c{
      .name = "MultiheadAttention self, dropout",
      .inputs = {&x},
      .store = &store,
      .forward = [&] { return attention.forward(x, x, x, mask, step, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{sum3(attention.backward(dy, cache, true))}; }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(MultiheadAttentionGradcheck, CrossAttentionToOneMemory) {
  ParameterStore store;
  Rng rng(39);
  MultiheadAttention attention(store, "attn", {.embed_dim = 4, .num_heads = 2}, rng);
  randomise_biases(store, 70);
  Tensor query = random_tensor({2, 3, 4}, 71), memory = random_tensor({2, 5, 4}, 72);
  MultiheadAttentionCache cache;
  GradcheckCase c{.name = "MultiheadAttention key = value",
                  .inputs = {&query, &memory},
                  .store = &store,
                  .forward = [&] { return attention.forward(query, memory, memory, Mask(), {}, &cache); },
                  .backward =
                      [&](const Tensor& dy) {
                        MultiheadAttentionGrads g = attention.backward(dy, cache, true);
                        g.key.vector() += g.value.vector();
                        return std::vector<Tensor>{g.query, g.key};
                      }};
  EXPECT_TRUE(check_gradients(c));
}

TEST(TransformerEncoderLayerGradcheck, PostNormWithMaskAndDropout) {
  ParameterStore store;
  Rng rng(37);
  TransformerEncoderLayer layer(store, "encoder.layers.0",
                                {.d_model = 8, .num_heads = 2, .dim_feedforward = 12, .dropout = 0.2f}, rng);
  randomise_biases(store, 60);
  Tensor x = random_tensor({2, 4, 8}, 38);
  Mask mask({2, 4});
  mask.set(3, true);
  mask.set(5, true);
  const DropoutStep step{.seed = 4, .step = 11, .training = true};
  TransformerEncoderLayerCache cache;
  GradcheckCase c{.name = "TransformerEncoderLayer",
                  .inputs = {&x},
                  .store = &store,
                  .forward = [&] { return layer.forward(x, mask, step, &cache); },
                  .backward = [&](const Tensor& dy) { return std::vector<Tensor>{layer.backward(dy, cache, true)}; }};
  EXPECT_TRUE(check_gradients(c));
}

}  // namespace
}  // namespace up
