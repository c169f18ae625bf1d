// Gate-isolation tests: with chosen weights one gate at a time is switched fully on or off, and
// the LSTM / GRU output must match the closed form derived in each test's comment. They pin
// PyTorch's gate order (i, f, g, o and r, z, n) and GRU's b_hn inside the reset product.
#include "core/nn/gru.h"
#include "core/nn/lstm.h"
#include "tests/common/gradcheck.h"

#include <gtest/gtest.h>

#include <cmath>

namespace up {
namespace {

constexpr float kSaturate = 1000.0f;  // σ(+1000) = 1 and σ(−1000) = 0 exactly in float

// Sets the H entries of gate `gate` in a (G*H) bias to value.
void set_gate_bias(ParameterStore& store, const std::string& name, int gate, int64_t H, float value) {
  float* b = store.find(name).value();
  for (int64_t k = 0; k < H; ++k) b[gate * H + k] = value;
}

void zero_all(ParameterStore& store) {
  for (float& v : store.values()) v = 0.0f;
}

// Every LSTM parameter zero except W_ig = identity (input size = H): g_t = tanh(x_t).
void only_candidate_identity(ParameterStore& store, int64_t H) {
  zero_all(store);
  float* w_ih = store.find("lstm.weight_ih_l0").value();  // (4H, H); rows 2H..3H are g
  for (int64_t k = 0; k < H; ++k) w_ih[(2 * H + k) * H + k] = 1.0f;
}

TEST(LstmGates, InputGateClosedGivesZeroOutput) {
  // i = 0  =>  c_t = f c_{t-1} + 0 = 0 for all t  =>  h = 0, whatever the other weights are.
  ParameterStore store;
  Rng rng(1);
  Lstm lstm(store, "lstm", {.input_size = 3, .hidden_size = 4}, rng);
  set_gate_bias(store, "lstm.bias_ih_l0", 0, 4, -kSaturate);
  const Tensor y = lstm.forward(testing::random_tensor({2, 5, 3}, 2), nullptr);
  for (int64_t k = 0; k < y.numel(); ++k) EXPECT_EQ(y[k], 0.0f);
}

TEST(LstmGates, OutputGateClosedGivesZeroOutput) {
  // o = 0  =>  h = o tanh(c) = 0, while the cell state is not zero.
  ParameterStore store;
  Rng rng(1);
  Lstm lstm(store, "lstm", {.input_size = 3, .hidden_size = 4}, rng);
  set_gate_bias(store, "lstm.bias_hh_l0", 3, 4, -kSaturate);
  LstmCache cache;
  const Tensor y = lstm.forward(testing::random_tensor({2, 5, 3}, 2), &cache);
  for (int64_t k = 0; k < y.numel(); ++k) EXPECT_EQ(y[k], 0.0f);
  EXPECT_GT(cache.layers[0].cell.vector().cwiseAbs().maxCoeff(), 0.01f);
}

TEST(LstmGates, OpenGatesIntegrateTheCandidate) {
  // All weights zero except W_ig = identity; i = f = o = 1 (saturated biases), no recurrence:
  //   c_t = c_{t-1} + tanh(x_t) = Σ_{s≤t} tanh(x_s),   h_t = tanh(c_t).
  const int64_t H = 3;
  ParameterStore store;
  Rng rng(1);
  Lstm lstm(store, "lstm", {.input_size = H, .hidden_size = H}, rng);
  only_candidate_identity(store, H);
  for (int gate : {0, 1, 3}) set_gate_bias(store, "lstm.bias_ih_l0", gate, H, kSaturate);
  const Tensor x = testing::random_tensor({2, 4, H}, 3);
  const Tensor y = lstm.forward(x, nullptr);
  for (int64_t b = 0; b < 2; ++b)
    for (int64_t k = 0; k < H; ++k) {
      double c = 0.0;
      for (int64_t t = 0; t < 4; ++t) {
        c += std::tanh(static_cast<double>(x.at({b, t, k})));
        EXPECT_NEAR(y.at({b, t, k}), std::tanh(c), 2e-6) << "b " << b << " t " << t << " k " << k;
      }
    }
}

TEST(LstmGates, HalfOpenForgetGateDecaysTheCell) {
  // W = 0 except W_ig = identity, all biases 0: i = f = o = 1/2, g = tanh(x_t):
  //   c_t = (c_{t-1} + tanh(x_t)) / 2,   h_t = tanh(c_t) / 2.
  const int64_t H = 2;
  ParameterStore store;
  Rng rng(1);
  Lstm lstm(store, "lstm", {.input_size = H, .hidden_size = H}, rng);
  only_candidate_identity(store, H);
  const Tensor x = testing::random_tensor({1, 6, H}, 4, -2.0f, 2.0f);
  const Tensor y = lstm.forward(x, nullptr);
  for (int64_t k = 0; k < H; ++k) {
    double c = 0.0;
    for (int64_t t = 0; t < 6; ++t) {
      c = 0.5 * (c + std::tanh(static_cast<double>(x.at({0, t, k}))));
      EXPECT_NEAR(y.at({0, t, k}), 0.5 * std::tanh(c), 2e-6);
    }
  }
}

TEST(GruGates, UpdateGateOpenKeepsTheZeroState) {
  // z = 1  =>  h_t = z h_{t-1} + (1 − z) n = h_{t-1} = h_{-1} = 0.
  ParameterStore store;
  Rng rng(1);
  Gru gru(store, "gru", {.input_size = 3, .hidden_size = 4}, rng);
  set_gate_bias(store, "gru.bias_ih_l0", 1, 4, kSaturate);
  const Tensor y = gru.forward(testing::random_tensor({2, 5, 3}, 2), nullptr);
  for (int64_t k = 0; k < y.numel(); ++k) EXPECT_EQ(y[k], 0.0f);
}

TEST(GruGates, ResetAndUpdateClosedForgetTheHistory) {
  // z = 0, r = 0  =>  h_t = n = tanh(x_t W_in^T + b_in + 0 ⊙ (...)), with random other weights;
  // and because b_hn sits inside the reset product, changing b_hn changes nothing.
  const int64_t I = 3, H = 4;
  ParameterStore store;
  Rng rng(1);
  Gru gru(store, "gru", {.input_size = I, .hidden_size = H}, rng);
  set_gate_bias(store, "gru.bias_ih_l0", 0, H, -kSaturate);
  set_gate_bias(store, "gru.bias_ih_l0", 1, H, -kSaturate);
  const Tensor x = testing::random_tensor({2, 5, I}, 5);
  const Tensor y = gru.forward(x, nullptr);
  const float* w = store.find("gru.weight_ih_l0").value();  // (3H, I); rows 2H..3H are n
  const float* b = store.find("gru.bias_ih_l0").value();
  for (int64_t bt = 0; bt < 2 * 5; ++bt)
    for (int64_t k = 0; k < H; ++k) {
      double a = b[2 * H + k];
      for (int64_t i = 0; i < I; ++i) a += static_cast<double>(w[(2 * H + k) * I + i]) * x[bt * I + i];
      EXPECT_NEAR(y[bt * H + k], std::tanh(a), 2e-6);
    }
  set_gate_bias(store, "gru.bias_hh_l0", 2, H, 3.0f);
  const Tensor y_other_bhn = gru.forward(x, nullptr);
  for (int64_t k = 0; k < y.numel(); ++k) EXPECT_EQ(y_other_bhn[k], y[k]);
}

TEST(GruGates, ResetOpenAddsTheRecurrentCandidate) {
  // W = 0 except W_hn = identity, z = 0, r = 1, b_in = 0.5, b_hn = 0.25:
  //   h_t = n_t = tanh(0.5 + h_{t-1} + 0.25); b_hn now counts, unlike above.
  const int64_t H = 2;
  ParameterStore store;
  Rng rng(1);
  Gru gru(store, "gru", {.input_size = 1, .hidden_size = H}, rng);
  zero_all(store);
  float* w_hh = store.find("gru.weight_hh_l0").value();  // (3H, H)
  for (int64_t k = 0; k < H; ++k) w_hh[(2 * H + k) * H + k] = 1.0f;
  set_gate_bias(store, "gru.bias_ih_l0", 0, H, kSaturate);
  set_gate_bias(store, "gru.bias_ih_l0", 1, H, -kSaturate);
  set_gate_bias(store, "gru.bias_ih_l0", 2, H, 0.5f);
  set_gate_bias(store, "gru.bias_hh_l0", 2, H, 0.25f);
  const Tensor y = gru.forward(Tensor({1, 4, 1}), nullptr);
  double h = 0.0;
  for (int64_t t = 0; t < 4; ++t) {
    h = std::tanh(0.75 + h);
    for (int64_t k = 0; k < H; ++k) EXPECT_NEAR(y.at({0, t, k}), h, 2e-6);
  }
}

TEST(RecurrentShapes, MismatchNamesLayerAndShapes) {
  ParameterStore store;
  Rng rng(1);
  Lstm lstm(store, "gftm.lstm", {.input_size = 5, .hidden_size = 4}, rng);
  try {
    lstm.forward(Tensor({2, 20, 4}), nullptr);
    FAIL() << "expected a shape error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gftm.lstm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(2, 20, 4)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(-1, -1, 5)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up
