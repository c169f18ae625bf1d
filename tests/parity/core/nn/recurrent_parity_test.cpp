// PyTorch parity of the LSTM, GRU, SmoothL1, AdamW + MultiStepLR, gradient clipping and the GFTM
// pre-training step (GFTM + head + L_Plan) against tests/reference/recurrent_reference.py: every
// case on the committed goldens (tests/reference/golden/recurrent/) and once more on a live re-run
// of the script when torch is importable. Machinery and tolerances: tests/common/golden.h.
#include "core/model/gftm_pretraining.h"
#include "core/nn/gru.h"
#include "core/nn/lstm.h"
#include "core/nn/smooth_l1_loss.h"
#include "core/optim/adamw.h"
#include "core/optim/gradient_clipping.h"
#include "core/optim/lr_schedule.h"
#include "tests/common/golden.h"

#include <gtest/gtest.h>

#include <sstream>

namespace up {
namespace {

namespace fs = std::filesystem;
using testing::compare;
using testing::compare_parameter_grads;
using testing::Golden;
using testing::kGradientTolerance;
using testing::kOutputTolerance;
using testing::ParityCase;

Golden load_case(const fs::path& dir, const std::string& name) { return Golden::load(dir / (name + ".safetensors")); }

Tensor scalar(float value) { return Tensor({1}, {value}); }

Tensor value_of(ParameterStore& store, const std::string& name) {
  ParamRef p = store.find(name);
  return Tensor(p.info().shape, std::vector<float>(p.value(), p.value() + p.info().numel));
}

Tensor gradient_of(ParameterStore& store, const std::string& name) {
  ParamRef p = store.find(name);
  return Tensor(p.info().shape, std::vector<float>(p.grad(), p.grad() + p.info().numel));
}

void set_gradient(ParameterStore& store, const std::string& name, const Tensor& g) {
  ASSERT_EQ(g.numel(), store.find(name).info().numel) << name;
  std::copy_n(g.data(), g.numel(), store.find(name).grad());
}

template <typename Layer, typename Cache, typename Config>
void check_recurrent(const fs::path& dir, const std::string& name) {
  const Golden golden = load_case(dir, name);
  ParameterStore store;
  Rng rng(0);
  const Config config{.input_size = golden.metadata_int("input_size"),
                      .hidden_size = golden.metadata_int("hidden_size"),
                      .num_layers = golden.metadata_int("num_layers")};
  Layer layer(store, name, config, rng);
  golden.load_parameters(store, name);
  Cache cache;
  EXPECT_TRUE(compare("y", layer.forward(golden.input("x"), &cache), golden.output("y"), kOutputTolerance));
  const Tensor dx = layer.backward(golden.grad_output("y"), cache, true);
  EXPECT_TRUE(compare("dx", dx, golden.grad_input("x"), kGradientTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, name, golden));
}

void check_smooth_l1(const fs::path& dir) {
  const Golden golden = load_case(dir, "smooth_l1");
  SmoothL1Cache cache;
  const float loss = smooth_l1_forward(golden.input("prediction"), golden.input("target"), &cache);
  EXPECT_TRUE(compare("loss", scalar(loss), golden.output("loss"), kOutputTolerance));
  EXPECT_TRUE(
      compare("dprediction", smooth_l1_backward(1.0f, cache), golden.grad_input("prediction"), kGradientTolerance));
}

std::vector<int64_t> integer_list(const std::string& text) {
  std::vector<int64_t> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(std::stoll(item));
  return values;
}

void check_adamw(const fs::path& dir) {
  const Golden golden = load_case(dir, "adamw");
  ParameterStore store;
  store.declare("fc.weight", {3, 4});
  store.declare("fc.bias", {3});
  golden.load_parameters(store, "fc");
  const float lr = static_cast<float>(golden.metadata_double("lr"));
  AdamW adamw(store, {.lr = lr,
                      .beta1 = static_cast<float>(golden.metadata_double("beta1")),
                      .beta2 = static_cast<float>(golden.metadata_double("beta2")),
                      .eps = static_cast<float>(golden.metadata_double("eps")),
                      .weight_decay = static_cast<float>(golden.metadata_double("weight_decay"))});
  const MultiStepLr schedule(lr, integer_list(golden.metadata("milestones")),
                             static_cast<float>(golden.metadata_double("gamma")));
  for (int step = 1; step <= 5; ++step) {
    const std::string tag = "step." + std::to_string(step) + ".";
    EXPECT_FLOAT_EQ(schedule.lr_at(step - 1), golden.output("lr")[step - 1]) << tag;
    for (const std::string name : {"weight", "bias"})
      set_gradient(store, "fc." + name, golden.tensor(tag + "grad_param." + name));
    adamw.step(schedule.lr_at(step - 1));
    for (const std::string name : {"weight", "bias"})
      EXPECT_TRUE(
          compare(tag + name, value_of(store, "fc." + name), golden.tensor(tag + "param." + name), kOutputTolerance));
  }
}

void check_clip(const fs::path& dir) {
  const Golden golden = load_case(dir, "clip");
  ParameterStore store;
  store.declare("fc.weight", {3, 5});
  store.declare("fc.bias", {3});
  for (const std::string name : {"weight", "bias"}) set_gradient(store, "fc." + name, golden.input("grad." + name));
  const double total = clip_grad_norm(store, golden.metadata_double("max_norm"));
  EXPECT_TRUE(compare("total_norm", scalar(static_cast<float>(total)), golden.output("total_norm"), kOutputTolerance));
  for (const std::string name : {"weight", "bias"})
    EXPECT_TRUE(
        compare("clipped " + name, gradient_of(store, "fc." + name), golden.output("grad." + name), kOutputTolerance));
}

// The phase-I trainer's step (core/model/gftm_pretraining.h) on the golden's weights and batch.
void check_gftm(const fs::path& dir) {
  const Golden golden = load_case(dir, "gftm");
  ParameterStore store;
  Rng rng(0);
  GftmPretrainingModel model(store, {.hidden = golden.metadata_int("hidden")}, rng);
  golden.load_parameters(store, "");
  EXPECT_TRUE(compare("prior", model.gftm().forward(golden.input("history"), nullptr), golden.output("prior"),
                      kOutputTolerance));
  EXPECT_TRUE(
      compare("predicted", model.predict(golden.input("history")), golden.output("predicted"), kOutputTolerance));
  const float loss = model.forward_backward(golden.input("history"), golden.input("future"));
  EXPECT_TRUE(compare("loss", scalar(loss), golden.output("loss"), kOutputTolerance));
  EXPECT_TRUE(compare_parameter_grads(store, "", golden));
}

std::vector<ParityCase> all_cases() {
  return {
      {"lstm", [](const fs::path& d) { check_recurrent<Lstm, LstmCache, LstmConfig>(d, "lstm"); }},
      {"gru", [](const fs::path& d) { check_recurrent<Gru, GruCache, GruConfig>(d, "gru"); }},
      {"smooth_l1", check_smooth_l1},
      {"adamw_multistep_lr", check_adamw},
      {"clip_grad_norm", check_clip},
      {"gftm_pretraining_step", check_gftm},
  };
}

class RecurrentParity : public ::testing::TestWithParam<ParityCase> {};

TEST_P(RecurrentParity, CommittedGolden) { GetParam().check(testing::committed_golden_dir("recurrent")); }

INSTANTIATE_TEST_SUITE_P(Cases, RecurrentParity, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) { return info.param.name; });

TEST(RecurrentParityLive, RerunsTheReferenceScript) { testing::run_live_parity("recurrent_reference.py", all_cases()); }

}  // namespace
}  // namespace up
