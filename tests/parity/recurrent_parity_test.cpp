// PyTorch parity of the LSTM, GRU, SmoothL1, AdamW + MultiStepLR, gradient clipping and the GFTM
// (+ head + L_Plan) against tests/reference/recurrent_reference.py's goldens. Every case runs on
// the committed goldens and, when torch is importable, on goldens the script writes live into the
// build tree, so a change on either side is caught.
//
// Error measure: max |ours − torch| / max |torch| over a tensor (relative to the tensor's scale,
// so near-zero elements do not blow it up); ≤ 1e-5 for outputs and optimiser states, ≤ 1e-4 for
// gradients.
#include "core/adamw.h"
#include "core/gftm.h"
#include "core/gradient_clipping.h"
#include "core/gru.h"
#include "core/lr_schedule.h"
#include "core/lstm.h"
#include "core/smooth_l1.h"
#include "storage/safetensors.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace up {
namespace {

namespace fs = std::filesystem;
constexpr double kOutputTolerance = 1e-5;
constexpr double kGradientTolerance = 1e-4;

// The goldens' directory for a source; empty when that source is unavailable.
fs::path golden_directory(const std::string& source) {
  if (source == "committed") return fs::path(UNIPLANNER_SOURCE_DIR) / "tests/reference/golden";
  static const fs::path live = [] {
    const fs::path out = fs::path(UNIPLANNER_BUILD_DIR) / "golden_live" / "recurrent";
    if (std::system("/usr/bin/python3 -c 'import torch' > /dev/null 2>&1") != 0) return fs::path();
    const std::string command = "/usr/bin/python3 " UNIPLANNER_SOURCE_DIR "/tests/reference/recurrent_reference.py --out " +
                                out.string() + " > /dev/null";
    if (std::system(command.c_str()) != 0) throw std::runtime_error("recurrent_reference.py failed");
    return out;
  }();
  return live;
}

double relative_error(const Tensor& ours, const Tensor& reference) {
  double worst = 0.0, scale = 0.0;
  for (int64_t k = 0; k < reference.numel(); ++k) {
    worst = std::max(worst, static_cast<double>(std::abs(ours[k] - reference[k])));
    scale = std::max(scale, static_cast<double>(std::abs(reference[k])));
  }
  return scale > 0.0 ? worst / scale : worst;
}

::testing::AssertionResult matches(const std::string& what, const Tensor& ours, const Tensor& reference,
                                   double tolerance) {
  if (ours.numel() != reference.numel())
    return ::testing::AssertionFailure() << what << ": " << ours.numel() << " values vs torch's "
                                         << shape_string(reference.shape());
  const double error = relative_error(ours, reference);
  if (error > tolerance)
    return ::testing::AssertionFailure() << what << ": relative error " << error << " > " << tolerance;
  return ::testing::AssertionSuccess() << what << ": " << error;
}

// A parameter's gradient as a tensor of its shape.
Tensor gradient_of(ParameterStore& store, const std::string& name) {
  ParamRef p = store.find(name);
  return Tensor(p.info().shape, std::vector<float>(p.grad(), p.grad() + p.info().numel));
}

Tensor value_of(ParameterStore& store, const std::string& name) {
  ParamRef p = store.find(name);
  return Tensor(p.info().shape, std::vector<float>(p.value(), p.value() + p.info().numel));
}

void expect_parameter_gradients(ParameterStore& store, const storage::TensorMap& golden) {
  for (const ParameterInfo& info : store.infos())
    EXPECT_TRUE(matches("grad." + info.name, gradient_of(store, info.name), golden.at("grad." + info.name),
                        kGradientTolerance));
}

class RecurrentParity : public ::testing::TestWithParam<std::string> {
 protected:
  storage::TensorMap load(const std::string& name) {
    const fs::path dir = golden_directory(GetParam());
    if (dir.empty()) return {};
    return storage::read_safetensors(dir / ("recurrent_" + name + ".safetensors")).tensors;
  }
};

#define LOAD_OR_SKIP(var, name)                                   \
  const storage::TensorMap var = load(name);                      \
  if (var.empty()) GTEST_SKIP() << "torch is not importable here"

template <typename Layer, typename Cache, typename Config>
void check_recurrent_layer(const storage::TensorMap& golden, const std::string& prefix, Config config) {
  ParameterStore store;
  Rng rng(0);
  Layer layer(store, prefix, config, rng);
  storage::tensors_to_parameters(golden, store, /*strict=*/false);
  Cache cache;
  const Tensor y = layer.forward(golden.at("x"), &cache);
  EXPECT_TRUE(matches(prefix + " y", y, golden.at("y"), kOutputTolerance));
  store.zero_grad();
  const Tensor dx = layer.backward(golden.at("dy"), cache, true);
  EXPECT_TRUE(matches(prefix + " dx", dx, golden.at("dx"), kGradientTolerance));
  expect_parameter_gradients(store, golden);
}

TEST_P(RecurrentParity, Lstm) {
  LOAD_OR_SKIP(golden, "lstm");
  check_recurrent_layer<Lstm, LstmCache>(golden, "lstm", LstmConfig{.input_size = 3, .hidden_size = 4, .num_layers = 2});
}

TEST_P(RecurrentParity, Gru) {
  LOAD_OR_SKIP(golden, "gru");
  check_recurrent_layer<Gru, GruCache>(golden, "gru", GruConfig{.input_size = 3, .hidden_size = 4, .num_layers = 2});
}

TEST_P(RecurrentParity, SmoothL1) {
  LOAD_OR_SKIP(golden, "smooth_l1");
  SmoothL1Cache cache;
  const float loss = smooth_l1_forward(golden.at("prediction"), golden.at("target"), &cache);
  EXPECT_TRUE(matches("loss", Tensor({1}, {loss}), golden.at("loss"), kOutputTolerance));
  EXPECT_TRUE(matches("dprediction", smooth_l1_backward(1.0f, cache), golden.at("dprediction"), kGradientTolerance));
}

TEST_P(RecurrentParity, AdamWFiveStepsUnderMultiStepLr) {
  LOAD_OR_SKIP(golden, "adamw");
  ParameterStore store;
  store.declare("fc.weight", {3, 4});
  store.declare("fc.bias", {3});
  storage::tensors_to_parameters(golden, store, /*strict=*/false);
  AdamW adamw(store, {.lr = 0.01f, .beta1 = 0.9f, .beta2 = 0.999f, .eps = 1e-8f, .weight_decay = 0.1f});
  const MultiStepLr schedule(0.01f, {2, 4}, 0.5f);
  for (int step = 1; step <= 5; ++step) {
    const std::string tag = "step" + std::to_string(step);
    EXPECT_FLOAT_EQ(schedule.lr_at(step - 1), golden.at("lr")[step - 1]) << tag;
    for (const std::string name : {"fc.weight", "fc.bias"}) {
      const Tensor& g = golden.at(tag + ".grad." + name);
      std::copy_n(g.data(), g.numel(), store.find(name).grad());
    }
    adamw.step(schedule.lr_at(step - 1));
    for (const std::string name : {"fc.weight", "fc.bias"})
      EXPECT_TRUE(matches(tag + "." + name, value_of(store, name), golden.at(tag + "." + name), kOutputTolerance));
  }
}

TEST_P(RecurrentParity, ClipGradNorm) {
  LOAD_OR_SKIP(golden, "clip");
  ParameterStore store;
  store.declare("fc.weight", {3, 5});
  store.declare("fc.bias", {3});
  for (const std::string name : {"fc.weight", "fc.bias"}) {
    const Tensor& g = golden.at("grad." + name);
    std::copy_n(g.data(), g.numel(), store.find(name).grad());
  }
  const double total = clip_grad_norm(store, 1.0);
  EXPECT_TRUE(matches("total_norm", Tensor({1}, {static_cast<float>(total)}), golden.at("total_norm"), kOutputTolerance));
  for (const std::string name : {"fc.weight", "fc.bias"})
    EXPECT_TRUE(matches("clipped." + name, gradient_of(store, name), golden.at("clipped." + name), kOutputTolerance));
}

TEST_P(RecurrentParity, GftmPretrainingStep) {
  LOAD_OR_SKIP(golden, "gftm");
  ParameterStore store;
  Rng rng(0);
  const GftmConfig config{.hidden = 8};
  const Gftm gftm(store, config, rng);
  const GftmHead head(store, config, rng);
  storage::tensors_to_parameters(golden, store, /*strict=*/false);
  GftmCache gftm_cache;
  GftmHeadCache head_cache;
  PlanLossCache loss_cache;
  const Tensor prior = gftm.forward(golden.at("history"), &gftm_cache);
  const Tensor predicted = head.forward(prior, &head_cache);
  const float loss = plan_loss_forward(predicted, golden.at("future"), &loss_cache);
  EXPECT_TRUE(matches("prior", prior, golden.at("prior"), kOutputTolerance));
  EXPECT_TRUE(matches("predicted", predicted, golden.at("predicted"), kOutputTolerance));
  EXPECT_TRUE(matches("loss", Tensor({1}, {loss}), golden.at("loss"), kOutputTolerance));
  store.zero_grad();
  gftm.backward(head.backward(plan_loss_backward(1.0f, loss_cache), head_cache), gftm_cache);
  expect_parameter_gradients(store, golden);
}

INSTANTIATE_TEST_SUITE_P(Goldens, RecurrentParity, ::testing::Values("committed", "live"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace up
