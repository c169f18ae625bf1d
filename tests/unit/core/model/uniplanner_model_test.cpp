// The UniPlanner model's phase contracts (ref/uniplanner.md §3-8): frozen GFTM does no backward work,
// S2D masks only in phase II and reports its share, HFTDN's zero-initialised injection leaves the
// phase-II network bit-identical, parameters round-trip through safetensors, and the paper sizes
// give GameFormer-Planner's parameter count. Inputs are the committed parity golden's tiny batch.
#include "core/model/uniplanner_model.h"

#include "core/geometry/angle.h"
#include "storage/safetensors.h"
#include "tests/common/scratch_dir.h"

#include <gtest/gtest.h>

#include <cstring>

namespace up::model {
namespace {

struct GoldenBatch {
  SceneBatch scene;
  Tensor candidates;
};

GoldenBatch golden_batch() {
  const auto file = storage::read_safetensors(std::filesystem::path(UNIPLANNER_SOURCE_DIR) /
                                              "tests/reference/golden/uniplanner_main.safetensors");
  const auto& t = file.tensors;
  GoldenBatch g;
  for (const SceneTensorField& field : scene_tensor_fields())
    g.scene.*field.in_batch = t.at("input." + std::string(field.key));
  g.candidates = t.at("input.candidates");
  return g;
}

double max_difference(const Tensor& a, const Tensor& b) {
  EXPECT_EQ(a.shape(), b.shape());
  double m = 0.0;
  for (int64_t i = 0; i < std::min(a.numel(), b.numel()); ++i)
    m = std::max(m, static_cast<double>(std::abs(a[i] - b[i])));
  return m;
}

double gradient_norm_under(const ParameterStore& store, const std::string& prefix) {
  double sum = 0.0;
  for (const ParameterInfo& info : store.infos())
    if (name_is_under(info.name, prefix))
      for (int64_t k = 0; k < info.numel; ++k) sum += std::pow(store.grads()[info.offset + k], 2);
  return std::sqrt(sum);
}

TEST(UniPlannerModel, FrozenGftmDoesNoBackwardWorkInPhaseTwo) {
  const GoldenBatch batch = golden_batch();
  UniPlannerModel model(tiny_config(), 3);
  model.set_mode(Mode::kMain);
  model.train_step({&batch.scene, nullptr}, DropoutStep{});
  EXPECT_EQ(model.gftm().lstm().backward_time_steps(), 0);
  EXPECT_EQ(model.gftm().gru().backward_time_steps(), 0);
  EXPECT_EQ(gradient_norm_under(model.parameters(), "gftm"), 0.0);
  EXPECT_EQ(gradient_norm_under(model.parameters(), "gftm_head"), 0.0);
  EXPECT_GT(gradient_norm_under(model.parameters(), "encoder"), 0.0);
  EXPECT_GT(gradient_norm_under(model.parameters(), "s2d"), 0.0);
  // (That the counters do count, in phase I's step: tests/gradcheck/core/model/gftm_test.cpp.)
}

TEST(UniPlannerModel, S2dMasksOnlyInPhaseTwoAndReportsItsShare) {
  const GoldenBatch batch = golden_batch();
  UniPlannerModel model(tiny_config(), 3);
  model.set_mode(Mode::kMain);
  const StepResult main = model.train_step({&batch.scene, nullptr}, DropoutStep{});
  ASSERT_EQ(main.outputs.s2d_mask.shape(), (Shape{2, 8}));
  double kept = 0.0;
  for (int64_t i = 0; i < main.outputs.s2d_mask.numel(); ++i) kept += main.outputs.s2d_mask[i];
  EXPECT_NEAR(main.s2d_masked_share, 1.0 - kept / 16.0, 1e-6);
  EXPECT_GT(main.s2d_masked_share, 0.0f);
  EXPECT_LT(main.s2d_masked_share, 1.0f);

  // Phase III and inference: no mask, so their outputs do not depend on ε while phase II's do.
  // (Two model instances may round differently in the last bit: Eigen's small products vectorise
  // by the address of each store, so the comparison across instances is at float precision.)
  UniPlannerConfig keep_all = tiny_config();
  keep_all.s2d_threshold = -1.0f;  // below any sigmoid output: nothing masked
  UniPlannerModel unmasked(keep_all, 3);
  const ModelInputs inputs{&batch.scene, &batch.candidates};
  const DropoutStep no_dropout;
  EXPECT_EQ(masked_share(unmasked.forward(inputs, Mode::kMain, no_dropout, nullptr).s2d_mask), 0.0f);
  EXPECT_GT(max_difference(model.forward(inputs, Mode::kMain, no_dropout, nullptr).plan,
                           unmasked.forward(inputs, Mode::kMain, no_dropout, nullptr).plan),
            1e-3);
  const ModelOutputs phase3 = model.forward(inputs, Mode::kHftdn, no_dropout, nullptr);
  EXPECT_TRUE(phase3.s2d_mask.empty());
  EXPECT_LT(max_difference(phase3.plan, unmasked.forward(inputs, Mode::kHftdn, no_dropout, nullptr).plan), 1e-5);
  EXPECT_LT(max_difference(model.forward(inputs, Mode::kInference, no_dropout, nullptr).plan,
                           unmasked.forward(inputs, Mode::kInference, no_dropout, nullptr).plan),
            1e-5);
  EXPECT_TRUE(model.evaluate(inputs).outputs.s2d_mask.empty());
  EXPECT_EQ(model.evaluate(inputs).s2d_masked_share, 0.0f);
}

TEST(UniPlannerModel, InferenceForwardWithoutCachesEqualsTheTrainingForwardBitForBit) {
  // The cache-free forward (evaluate, closed loop) runs the same arithmetic as the forward a
  // training step caches for backward; in evaluation mode (no dropout) every output is identical.
  const GoldenBatch batch = golden_batch();
  UniPlannerModel model(tiny_config(), 3);
  const ModelInputs inputs{&batch.scene, &batch.candidates};
  for (Mode mode : {Mode::kMain, Mode::kHftdn, Mode::kInference}) {
    ModelCache cache;
    const ModelOutputs cached = model.forward(inputs, mode, DropoutStep{}, &cache);
    const ModelOutputs uncached = model.forward(inputs, mode, DropoutStep{}, nullptr);
    EXPECT_EQ(cached.plan.values(), uncached.plan.values()) << mode_name(mode);
    EXPECT_EQ(cached.s2d_mask.values(), uncached.s2d_mask.values()) << mode_name(mode);
    ASSERT_EQ(cached.levels.size(), uncached.levels.size());
    for (size_t k = 0; k < cached.levels.size(); ++k) {
      EXPECT_EQ(cached.levels[k].trajectory.values(), uncached.levels[k].trajectory.values()) << k;
      EXPECT_EQ(cached.levels[k].score.values(), uncached.levels[k].score.values()) << k;
    }
  }
}

TEST(UniPlannerModel, ZeroInitialisedHftdnLeavesPhaseTwoOutputsBitIdentical) {
  // Phase III changes the phase-II computation only by adding HFTDN's guide to the planner's
  // pooled feature. The zero-initialised injection makes that guide exactly +0.0 in every bit, and
  // x + (+0.0) == x bit for bit for every non-NaN x, so phase III starts exactly where phase II
  // ended. (Comparing two whole forward passes bit for bit is not a valid check here: the engine's
  // small Eigen products vectorise by heap address, so two runs may differ in the last bit.)
  const GoldenBatch batch = golden_batch();
  UniPlannerConfig config = tiny_config();
  config.use_s2d = false;  // phase III also switches S2D's mask off: a separate, intended change
  UniPlannerModel phase3(config, 6);
  Rng rng(1);
  ParameterStore store;
  const HftdnGuide guide_module(store, "hftdn", config, rng);
  Tensor env({2, config.modes, config.d});
  for (int64_t i = 0; i < env.numel(); ++i) env[i] = std::sin(0.37f * static_cast<float>(i)) * 3.0f;
  const Tensor guide = guide_module.forward(batch.candidates, env, DropoutStep{}, nullptr);
  ASSERT_EQ(guide.shape(), (Shape{2, 2 * config.d}));
  for (int64_t i = 0; i < guide.numel(); ++i) {
    uint32_t bits = 0;
    std::memcpy(&bits, &guide.data()[i], sizeof(bits));
    ASSERT_EQ(bits, 0u) << "guide element " << i << " is not +0.0";
  }
  const ModelOutputs before = phase3.forward({&batch.scene, nullptr}, Mode::kMain, DropoutStep{}, nullptr);
  phase3.set_mode(Mode::kHftdn);
  const ModelOutputs after = phase3.forward({&batch.scene, &batch.candidates}, Mode::kHftdn, DropoutStep{}, nullptr);
  EXPECT_LT(max_difference(before.plan, after.plan), 1e-5);
  for (size_t k = 0; k < before.levels.size(); ++k)
    EXPECT_LT(max_difference(before.levels[k].trajectory, after.levels[k].trajectory), 1e-5);
  // The first phase-III step: only the injection learns (its zero weight passes no gradient back).
  phase3.parameters().zero_grad();
  phase3.train_step({&batch.scene, &batch.candidates}, DropoutStep{});
  EXPECT_GT(gradient_norm_under(phase3.parameters(), "hftdn.injection"), 0.0);
  EXPECT_EQ(gradient_norm_under(phase3.parameters(), "hftdn.udtgm"), 0.0);
  EXPECT_EQ(gradient_norm_under(phase3.parameters(), "planner"), 0.0);
  EXPECT_EQ(gradient_norm_under(phase3.parameters(), "encoder"), 0.0);
}

TEST(UniPlannerModel, HftdnNeedsCandidates) {
  const GoldenBatch batch = golden_batch();
  UniPlannerModel model(tiny_config(), 1);
  model.set_mode(Mode::kHftdn);
  EXPECT_THROW(model.train_step({&batch.scene, nullptr}, DropoutStep{}), std::invalid_argument);
  model.set_mode(Mode::kInference);
  EXPECT_THROW(model.train_step({&batch.scene, &batch.candidates}, DropoutStep{}), std::logic_error);
}

TEST(UniPlannerModel, ParametersRoundTripThroughSafetensors) {
  const GoldenBatch batch = golden_batch();
  const auto path = testing::scratch_dir() / "model.safetensors";
  UniPlannerModel model(tiny_config(), 11);
  const ModelInputs inputs{&batch.scene, &batch.candidates};
  const Tensor plan = model.evaluate(inputs).outputs.plan;
  const std::vector<float> original(model.parameters().values().begin(), model.parameters().values().end());
  storage::export_parameters(path, model.parameters());
  const UniPlannerModel other(tiny_config(), 12);
  storage::tensors_to_parameters(storage::parameters_to_tensors(other.parameters()), model.parameters());
  EXPECT_GT(max_difference(model.evaluate(inputs).outputs.plan, plan), 1e-3);
  storage::import_parameters(path, model.parameters());
  const auto restored = model.parameters().values();
  ASSERT_EQ(std::memcmp(restored.data(), original.data(), sizeof(float) * original.size()), 0);
  EXPECT_LT(max_difference(model.evaluate(inputs).outputs.plan, plan), 1e-5);
  // A PyTorch user can load the exported file: every name and shape matches the reference's modules.
  if (std::system("/usr/bin/python3 -c 'import torch' > /dev/null 2>&1") == 0) {
    EXPECT_EQ(testing::run_reference_script("uniplanner_reference.py", "load --weights " + path.string()), 0);
  }
}

TEST(UniPlannerModel, BadInputShapesNameTheTensor) {
  GoldenBatch batch = golden_batch();
  UniPlannerModel model(tiny_config(), 1);
  batch.scene.lanes = Tensor({2, 3, 19, 7});
  try {
    model.evaluate({&batch.scene, &batch.candidates});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lanes"), std::string::npos) << e.what();
  }
}

TEST(UniPlannerConfig, PaperSizesGiveGameFormerPlannersParameterCount) {
  // GameFormer-Planner at 3 encoder layers and 2 interaction levels: 9,962,979 (ref/gameformer.md §2.7).
  UniPlannerConfig gameformer = paper_config();
  gameformer.use_gftm = gameformer.use_s2d = gameformer.use_hftdn = false;
  gameformer.decoder_levels = 2;
  EXPECT_EQ(UniPlannerModel(gameformer, 0).parameter_count(), 9962979);
  // UniPlanner's paper config (level 0 only, + GFTM and head, S2D, prior projection, HFTDN), as
  // counted by the PyTorch reference.
  EXPECT_EQ(UniPlannerModel(paper_config(), 0).parameter_count(), 7813585);
}

TEST(UniPlannerConfig, InconsistentSizesAreRejectedByName) {
  UniPlannerConfig c = tiny_config();
  c.lane_points = 15;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = tiny_config();
  c.heads = 3;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = tiny_config();
  c.use_gftm = false;  // S2D without GFTM
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(config_preset("huge"), std::invalid_argument);
  EXPECT_EQ(config_preset("paper").encoder_tokens(), 237);
}

TEST(OpenLoopMetrics, ExactHeadingWrapAndValidNeighbours) {
  EXPECT_NEAR(wrap_angle(3.5 * M_PI), -0.5 * M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-3.5 * M_PI), 0.5 * M_PI, 1e-12);
  EXPECT_EQ(wrap_angle(-M_PI), -M_PI);  // [−π, π): core/geometry/angle.h
  // fmod(Δ + π, 2π) − π would give −2π + 0.1 for Δ = −2π + 0.1 ... the exact wrap gives 0.1.
  EXPECT_NEAR(std::abs(wrap_angle(-2 * M_PI + 0.1)), 0.1, 1e-12);
  Tensor plan({1, 2, 3}, std::vector<float>{1, 0, 0, 2, 0, 3.0f});
  Tensor gt({1, 2, 3}, std::vector<float>{1, 1, 0, 2, 0, -3.0f});
  Tensor mu({1, 2, 2, 2}, std::vector<float>{1, 1, 2, 2, 9, 9, 9, 9});
  Tensor nf({1, 2, 2, 3}, std::vector<float>{1, 1, 0, 2, 3, 0, 0, 0, 0, 0, 0, 0});  // 2nd invalid
  const OpenLoopMetrics m = open_loop_metrics(plan, gt, mu, nf);
  EXPECT_NEAR(m.planner_ade, 0.5, 1e-9);
  EXPECT_NEAR(m.planner_fde, 0.0, 1e-9);
  EXPECT_NEAR(m.planner_fhe, 2 * M_PI - 6.0, 1e-6);
  EXPECT_EQ(m.valid_neighbors, 1);
  EXPECT_NEAR(m.predictor_ade, 0.5, 1e-9);
  EXPECT_NEAR(m.predictor_fde, 1.0, 1e-9);
}

}  // namespace
}  // namespace up::model
