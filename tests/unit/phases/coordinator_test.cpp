// The coordinator's mechanics on the toy pipeline (tests/common/toy_pipeline.h), one process:
// the phase sequence, skip-if-done, re-running what a configuration change invalidates, exact
// resume after stops at random steps, fallback past a corrupt checkpoint, and frozen-parameter
// integrity across phases.
#include "phases/coordinator.h"

#include "core/tensor/random.h"
#include "phases/stop_signal.h"
#include "storage/checkpoint.h"
#include "tests/common/toy_pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace up::phases {
namespace {

RunConfig toy_config(const std::string& name) {
  RunConfig config;
  config.run_dir = (std::filesystem::temp_directory_path() / ("uniplanner_coordinator_test_" + name)).string();
  std::filesystem::remove_all(config.run_dir);
  config.gftm.epochs = 3;
  config.gftm.batch_size = 8;
  config.gftm.lr = 1e-2;
  config.gftm.lr_milestones = {2};
  config.main.epochs = 2;
  config.main.batch_size = 8;
  config.main.lr = 1e-2;
  config.main.grad_clip = 1.0;
  config.hftdn.epochs = 2;
  config.hftdn.batch_size = 8;
  config.hftdn.lr = 1e-2;
  config.checkpoint.every_steps = 2;
  config.checkpoint.keep_last = 2;
  return config;
}

const dist::Communicator& single_process() {
  static dist::Communicator comm(dist::Communicator::Mode::kSingleProcess);
  return comm;
}

RunReport run(const RunConfig& config, testing::ToyPipelineOptions options = {}) {
  testing::ToyPipeline pipeline(options);
  return run_pipeline(config, pipeline, single_process());
}

std::string params_sha256(const std::string& path) {
  return storage::parameters_sha256(storage::read_checkpoint(path).parameters);
}

const storage::CheckpointTensor& parameter(const storage::CheckpointState& state, const std::string& name) {
  for (const storage::CheckpointTensor& t : state.parameters)
    if (t.name == name) return t;
  throw std::out_of_range(name);
}

TEST(Coordinator, RunsThePhasesInOrderAndWritesTheResults) {
  const RunConfig config = toy_config("order");
  const RunReport report = run(config);
  ASSERT_TRUE(report.finished);
  ASSERT_EQ(report.phases.size(), 4u);
  EXPECT_EQ(report.phases[0].phase, "gftm");
  EXPECT_EQ(report.phases[1].phase, "main");
  EXPECT_EQ(report.phases[2].phase, "dictionary");
  EXPECT_EQ(report.phases[3].phase, "hftdn");
  for (const PhaseReport& phase : report.phases) EXPECT_NE(phase.outcome.find_first_of("tb"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(config.run_dir + "/final.ckpt"));
  EXPECT_EQ(params_sha256(config.run_dir + "/final.ckpt"),
            params_sha256(config.run_dir + "/checkpoints/hftdn-final.ckpt"));
  const double loss = metric_value(report.phases[1].metrics, "final_loss");
  EXPECT_TRUE(std::isfinite(loss));
  EXPECT_TRUE(std::isfinite(metric_value(report.phases[3].metrics, "heldout_ade")));
  EXPECT_NE(results_table(report).find("| hftdn | trained |"), std::string::npos) << results_table(report);
  // The final checkpoints replace the periodic ones.
  EXPECT_TRUE(RunDirectory(config.run_dir).step_checkpoints(Phase::kMain).empty());
}

TEST(Coordinator, TrainingLowersTheLoss) {
  RunConfig config = toy_config("loss");
  config.gftm.epochs = 1;
  const double one_epoch = metric_value(run(config).phases[0].metrics, "final_loss");
  config = toy_config("loss");
  config.gftm.epochs = 8;
  config.gftm.lr_milestones = {};
  const double eight_epochs = metric_value(run(config).phases[0].metrics, "final_loss");
  EXPECT_LT(eight_epochs, one_epoch * 0.8);
}

TEST(Coordinator, SkipsWhatIsDoneAndRedoesWhatAConfigurationChangeInvalidates) {
  RunConfig config = toy_config("skip");
  run(config);
  const std::string first = params_sha256(config.run_dir + "/final.ckpt");
  testing::ToyPipeline pipeline({});
  RunReport again = run_pipeline(config, pipeline, single_process());
  EXPECT_EQ(pipeline.train_calls, 0);
  for (const PhaseReport& phase : again.phases) EXPECT_EQ(phase.outcome, "skipped (done)") << phase.phase;
  EXPECT_EQ(params_sha256(config.run_dir + "/final.ckpt"), first);
  EXPECT_TRUE(std::isfinite(metric_value(again.phases[3].metrics, "heldout_fde")));

  config.main.lr = 5e-3;  // invalidates main and hftdn, not gftm or the dictionary
  testing::ToyPipeline changed({});
  again = run_pipeline(config, changed, single_process());
  EXPECT_EQ(again.phases[0].outcome, "skipped (done)");
  EXPECT_EQ(again.phases[1].outcome, "trained");
  EXPECT_EQ(again.phases[2].outcome, "skipped (done)");
  EXPECT_EQ(again.phases[3].outcome, "trained");
  EXPECT_NE(params_sha256(config.run_dir + "/final.ckpt"), first);
}

TEST(Coordinator, StoppedAtRandomStepsAndResumedEndsBitIdentical) {
  const RunConfig reference = toy_config("resume_reference");
  run(reference);
  const std::string expected = params_sha256(reference.run_dir + "/final.ckpt");
  // 6 + 4 + 4 = 14... steps: 18 gftm (3 epochs x 6), 12 main, 12 hftdn = 42 train calls.
  Rng rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    RunConfig config = toy_config("resume_" + std::to_string(trial));
    int64_t stops = 0;
    for (int attempt = 0; attempt < 20; ++attempt) {
      clear_stop_request();
      const int64_t stop_at = 1 + static_cast<int64_t>(rng.below(15));
      if (run(config, {.stop_after_calls = stop_at}).finished) break;
      ++stops;
    }
    clear_stop_request();
    EXPECT_GE(stops, 1);
    EXPECT_EQ(params_sha256(config.run_dir + "/final.ckpt"), expected) << "trial " << trial;
  }
}

TEST(Coordinator, FallsBackPastACorruptCheckpoint) {
  const RunConfig reference = toy_config("fallback_reference");
  run(reference);
  RunConfig config = toy_config("fallback");
  clear_stop_request();
  ASSERT_FALSE(run(config, {.stop_after_calls = 11}).finished);  // stopped inside gftm, step 11
  clear_stop_request();
  const std::vector<std::string> saved = RunDirectory(config.run_dir).step_checkpoints(Phase::kGftm);
  ASSERT_GE(saved.size(), 2u);
  std::filesystem::resize_file(saved.front(), std::filesystem::file_size(saved.front()) / 2);
  ASSERT_TRUE(run(config).finished);
  EXPECT_EQ(params_sha256(config.run_dir + "/final.ckpt"), params_sha256(reference.run_dir + "/final.ckpt"));
}

TEST(Coordinator, FrozenGftmIsBitIdenticalFromPhaseOneToPhaseThree) {
  const RunConfig config = toy_config("frozen");
  run(config);
  const auto gftm = storage::read_checkpoint(config.run_dir + "/checkpoints/gftm-final.ckpt");
  const auto main = storage::read_checkpoint(config.run_dir + "/checkpoints/main-final.ckpt");
  const auto hftdn = storage::read_checkpoint(config.run_dir + "/final.ckpt");
  EXPECT_FALSE(parameter(gftm, "gftm.w").frozen);
  EXPECT_TRUE(parameter(main, "gftm.w").frozen);
  EXPECT_TRUE(parameter(hftdn, "gftm.w").frozen);
  EXPECT_TRUE(parameter(hftdn, "main.c").frozen);
  EXPECT_FALSE(parameter(hftdn, "hftdn.d").frozen);
  EXPECT_EQ(parameter(main, "gftm.w").values, parameter(gftm, "gftm.w").values);
  EXPECT_EQ(parameter(hftdn, "gftm.w").values, parameter(gftm, "gftm.w").values);
  EXPECT_EQ(parameter(hftdn, "main.b").values, parameter(main, "main.b").values);
  EXPECT_NE(parameter(hftdn, "hftdn.d").values, std::vector<float>(4, 0.0f));
}

TEST(Coordinator, ATamperedFrozenParameterIsRefused) {
  RunConfig config = toy_config("tamper");
  run(config);
  const std::string main_path = config.run_dir + "/checkpoints/main-final.ckpt";
  storage::CheckpointState main = storage::read_checkpoint(main_path);
  for (storage::CheckpointTensor& t : main.parameters)
    if (t.name == "gftm.w") t.values[3] += 1e-3f;
  storage::write_checkpoint(main_path, main);  // a valid file whose frozen GFTM differs from phase I's
  config.hftdn.lr = 2e-2;                      // make phase III run again
  try {
    run(config);
    FAIL() << "the tampered GFTM was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frozen parameter 'gftm.w' is not bit-identical"), std::string::npos)
        << e.what();
  }
}

TEST(Coordinator, AblationsSkipTheirPhases) {
  RunConfig config = toy_config("ablation");
  config.ablation.hftdn = false;
  const RunReport report = run(config);
  ASSERT_TRUE(report.finished);
  EXPECT_EQ(report.phases[2].outcome, "off (ablation)");
  EXPECT_EQ(report.phases[3].outcome, "off (ablation)");
  EXPECT_EQ(params_sha256(config.run_dir + "/final.ckpt"),
            params_sha256(config.run_dir + "/checkpoints/main-final.ckpt"));
}

TEST(Coordinator, ABatchThatDoesNotFitIsAClearError) {
  RunConfig config = toy_config("batch");
  config.gftm.batch_size = 1000;
  try {
    run(config);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("larger than the 48 training examples"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace up::phases
