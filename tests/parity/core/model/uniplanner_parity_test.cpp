// PyTorch parity of the whole UniPlanner network at the tiny config, one golden per phase, written by
// tests/reference/uniplanner_reference.py golden --phase {gftm,main,hftdn}. The goldens carry the
// inputs, every parameter (loaded here by state_dict name), the forward outputs and loss terms,
// and the gradient of every parameter the phase trains.
//
// Error measure: max |ours − torch| / max |torch|, ≤ 1e-4. For outputs the scale is the tensor's
// own. For a gradient it is the largest torch gradient of the parameter's module (the name without
// its last component: a layer's weight and bias together), because some biases have a gradient
// that is zero in exact arithmetic (a score head's last bias receives Σ_m dCE/dlogit_m = 0), where
// a per-tensor ratio would compare float noise with float noise.
// The goldens are computed in float64 from the float32 weights and inputs, so the error is ours
// alone. The largest (main phase, ~8e-5) is the interaction level's score.2.weight, whose gradient
// is a sum of terms that cancel (softmax-CE logit gradients sum to zero); PyTorch's own float32
// run is 7.7e-5 off the same float64 answer there.
// Parameters a phase does not train must come out with exactly zero gradient. Phase I runs the
// trainer's own step: the GFTM and its head alone (core/model/gftm_pretraining.h), loaded from the
// golden's network parameters.
#include "core/model/gftm_pretraining.h"
#include "core/model/uniplanner_model.h"
#include "storage/safetensors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

namespace up::model {
namespace {

constexpr double kTolerance = 1e-4;

storage::TensorMap load_golden(const std::string& phase) {
  const std::filesystem::path path = std::filesystem::path(UNIPLANNER_SOURCE_DIR) / "tests/reference/golden" /
                                     ("uniplanner_" + phase + ".safetensors");
  return storage::read_safetensors(path).tensors;
}

// Tensors under "<prefix>." with the prefix removed.
storage::TensorMap with_prefix(const storage::TensorMap& all, const std::string& prefix) {
  storage::TensorMap out;
  for (const auto& [name, tensor] : all)
    if (name.rfind(prefix + ".", 0) == 0) out.emplace(name.substr(prefix.size() + 1), tensor);
  return out;
}

double& worst_error() {  // the largest error of the running test, printed at its end
  static double worst = 0.0;
  return worst;
}

double max_abs(const Tensor& t) {
  double m = 0.0;
  for (int64_t k = 0; k < t.numel(); ++k) m = std::max(m, static_cast<double>(std::abs(t[k])));
  return m;
}

// scale <= 0 means the reference tensor's own max |value|.
::testing::AssertionResult matches(const std::string& what, const Tensor& ours, const Tensor& reference,
                                   double scale = 0.0) {
  if (ours.numel() != reference.numel())
    return ::testing::AssertionFailure() << what << ": " << shape_string(ours.shape()) << " vs torch's "
                                         << shape_string(reference.shape());
  double worst = 0.0;
  for (int64_t k = 0; k < reference.numel(); ++k)
    worst = std::max(worst, static_cast<double>(std::abs(ours[k] - reference[k])));
  if (scale <= 0.0) scale = max_abs(reference);
  const double error = scale > 0.0 ? worst / scale : worst;
  worst_error() = std::max(worst_error(), error);
  if (std::getenv("UNIPLANNER_PARITY_VERBOSE")) std::cout << what << " " << error << "\n";
  if (!(error <= kTolerance))
    return ::testing::AssertionFailure() << what << ": relative error " << error << " > " << kTolerance;
  return ::testing::AssertionSuccess();
}

Tensor scalar(double value) { return Tensor({1}, std::vector<float>{static_cast<float>(value)}); }

SceneBatch scene_from(const storage::TensorMap& inputs) {
  SceneBatch scene;
  for (const SceneTensorField& field : scene_tensor_fields()) scene.*field.in_batch = inputs.at(std::string(field.key));
  return scene;
}

// Every parameter gradient against torch's: trained ones within tolerance, the rest exactly zero.
std::string module_of(const std::string& name) { return name.substr(0, name.rfind('.')); }

void expect_gradients(const ParameterStore& store, const storage::TensorMap& golden) {
  std::map<std::string, double> module_scale;
  for (const ParameterInfo& info : store.infos())
    if (auto it = golden.find("grad." + info.name); it != golden.end())
      module_scale[module_of(info.name)] = std::max(module_scale[module_of(info.name)], max_abs(it->second));
  int trained = 0;
  for (const ParameterInfo& info : store.infos()) {
    const float* g = store.grads().data() + info.offset;
    const Tensor ours(info.shape, std::vector<float>(g, g + info.numel));
    const auto reference = golden.find("grad." + info.name);
    if (reference != golden.end()) {
      EXPECT_FALSE(info.frozen) << info.name;
      EXPECT_TRUE(matches("grad." + info.name, ours, reference->second, module_scale.at(module_of(info.name))));
      ++trained;
    } else {
      EXPECT_TRUE(info.frozen) << info.name << " is trainable but torch computed no gradient for it";
      for (int64_t k = 0; k < info.numel; ++k) ASSERT_EQ(g[k], 0.0f) << info.name << " (frozen) got a gradient";
    }
  }
  EXPECT_GT(trained, 0);
  const auto golden_gradients =
      std::count_if(golden.begin(), golden.end(), [](const auto& entry) { return entry.first.starts_with("grad."); });
  EXPECT_EQ(trained, golden_gradients) << "torch computed gradients of parameters the store does not have";
}

class UniPlannerParity : public ::testing::TestWithParam<std::string> {};

TEST_P(UniPlannerParity, ForwardLossesAndEveryGradient) {
  const std::string phase = GetParam();
  const storage::TensorMap golden = load_golden(phase);
  const storage::TensorMap inputs = with_prefix(golden, "input");
  const storage::TensorMap outputs = with_prefix(golden, "output");
  worst_error() = 0.0;
  struct PrintWorst {
    std::string phase;
    ~PrintWorst() { std::cout << "parity phase=" << phase << " worst_relative_error=" << worst_error() << "\n"; }
  } print_worst{phase};
  if (phase == "gftm") {
    ParameterStore store;
    Rng rng(1);
    GftmPretrainingModel pretraining(store, gftm_config(tiny_config()), rng);
    storage::tensors_to_parameters(with_prefix(golden, "param"), store, /*strict=*/false);
    const float loss = pretraining.forward_backward(inputs.at("history"), inputs.at("ego_agent_future"));
    EXPECT_TRUE(matches("loss", scalar(loss), outputs.at("loss")));
    expect_gradients(store, golden);
    return;
  }
  UniPlannerModel model(tiny_config(), 1);
  storage::tensors_to_parameters(with_prefix(golden, "param"), model.parameters(), /*strict=*/true);
  model.set_mode(phase == "main" ? Mode::kMain : Mode::kHftdn);
  model.parameters().zero_grad();

  const SceneBatch scene = scene_from(inputs);
  const StepResult r = model.train_step({&scene, &inputs.at("candidates")}, DropoutStep{});
  EXPECT_TRUE(matches("plan", r.outputs.plan, outputs.at("plan")));
  for (size_t k = 0; k < r.outputs.levels.size(); ++k) {
    const std::string level = "level_" + std::to_string(k);
    EXPECT_TRUE(matches(level + "_interactions", r.outputs.levels[k].trajectory, outputs.at(level + "_interactions")));
    EXPECT_TRUE(matches(level + "_scores", r.outputs.levels[k].score, outputs.at(level + "_scores")));
  }
  EXPECT_TRUE(matches("loss", scalar(r.loss), outputs.at("loss")));
  EXPECT_TRUE(matches("loss_plan", scalar(r.loss_plan), outputs.at("loss_plan")));
  EXPECT_TRUE(matches("loss_gmm", scalar(r.loss_gmm), outputs.at("loss_gmm")));
  EXPECT_TRUE(matches("loss_score", scalar(r.loss_score), outputs.at("loss_score")));
  EXPECT_TRUE(matches("planner_ade", scalar(r.metrics.planner_ade), outputs.at("planner_ade")));
  EXPECT_TRUE(matches("planner_fde", scalar(r.metrics.planner_fde), outputs.at("planner_fde")));
  EXPECT_TRUE(matches("planner_ahe", scalar(r.metrics.planner_ahe), outputs.at("planner_ahe")));
  EXPECT_TRUE(matches("planner_fhe", scalar(r.metrics.planner_fhe), outputs.at("planner_fhe")));
  EXPECT_TRUE(matches("predictor_ade", scalar(r.metrics.predictor_ade), outputs.at("predictor_ade")));
  EXPECT_TRUE(matches("predictor_fde", scalar(r.metrics.predictor_fde), outputs.at("predictor_fde")));
  if (phase == "main") {
    EXPECT_TRUE(matches("s2d_mask", r.outputs.s2d_mask, outputs.at("s2d_mask")));
  } else {
    EXPECT_TRUE(r.outputs.s2d_mask.empty()) << "S2D must not mask in phase III";
  }
  expect_gradients(model.parameters(), golden);
}

INSTANTIATE_TEST_SUITE_P(Phases, UniPlannerParity, ::testing::Values("gftm", "main", "hftdn"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace up::model
