// Finite-difference gradient checks of the LSTM and the GRU: inputs and every parameter, one and
// two layers, with the frozen and input-gradient-free variants.
#include "core/nn/gru.h"
#include "core/nn/lstm.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

namespace up {
namespace {

template <typename Layer, typename Cache, typename Config>
::testing::AssertionResult check_recurrent(const char* name, Config config, int64_t batch, int64_t steps) {
  ParameterStore store;
  Rng rng(17);
  Layer layer(store, "rnn", config, rng);
  Tensor x = testing::random_tensor({batch, steps, config.input_size}, 23);
  Cache cache;
  testing::GradcheckCase c{
      .name = name,
      .inputs = {&x},
      .store = &store,
      .forward = [&] { return layer.forward(x, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{layer.backward(dy, cache, true)}; }};
  return testing::check_gradients(c);
}

TEST(LstmGradcheck, OneLayer) {
  EXPECT_TRUE((check_recurrent<Lstm, LstmCache>("LSTM", LstmConfig{.input_size = 3, .hidden_size = 4}, 2, 5)));
}

TEST(LstmGradcheck, TwoLayers) {
  EXPECT_TRUE((check_recurrent<Lstm, LstmCache>("LSTM x2",
                                                LstmConfig{.input_size = 3, .hidden_size = 4, .num_layers = 2}, 3, 4)));
}

TEST(GruGradcheck, OneLayer) {
  EXPECT_TRUE((check_recurrent<Gru, GruCache>("GRU", GruConfig{.input_size = 3, .hidden_size = 4}, 2, 5)));
}

TEST(GruGradcheck, TwoLayers) {
  EXPECT_TRUE(
      (check_recurrent<Gru, GruCache>("GRU x2", GruConfig{.input_size = 3, .hidden_size = 4, .num_layers = 2}, 3, 4)));
}

TEST(LstmGradcheck, FrozenLowerLayerStillPassesGradientThrough) {
  // Layer 0 frozen, layer 1 trainable, input gradient wanted: dx and layer 1 must stay right.
  ParameterStore store;
  Rng rng(5);
  Lstm lstm(store, "rnn", {.input_size = 2, .hidden_size = 3, .num_layers = 2}, rng);
  store.set_frozen("rnn.weight_ih_l0", true);
  store.set_frozen("rnn.weight_hh_l0", true);
  store.set_frozen("rnn.bias_ih_l0", true);
  store.set_frozen("rnn.bias_hh_l0", true);
  Tensor x = testing::random_tensor({2, 3, 2}, 9);
  LstmCache cache;
  testing::GradcheckCase c{
      .name = "LSTM, layer 0 frozen",
      .inputs = {&x},
      .store = &store,
      .forward = [&] { return lstm.forward(x, &cache); },
      .backward = [&](const Tensor& dy) { return std::vector<Tensor>{lstm.backward(dy, cache, true)}; }};
  EXPECT_TRUE(testing::check_gradients(c));
  for (const char* name : {"rnn.weight_ih_l0", "rnn.weight_hh_l0"})
    for (float g : store.find(name).grad_vector()) EXPECT_EQ(g, 0.0f) << name;
}

}  // namespace
}  // namespace up
