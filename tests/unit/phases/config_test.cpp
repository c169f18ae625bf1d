// The run configuration: YAML loading, key=value overrides, and the clear errors for unknown
// keys and bad values (phases/config_file.h, phases/run_config.h).
#include "phases/config_file.h"
#include "phases/coordinator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace up::phases {
namespace {

std::string write_yaml(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("uniplanner_config_test_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

// The error message of `load_run_config(path, overrides)`, or "" when it loads.
std::string load_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    load_run_config(path, overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedConfigsLoadWithThePaperSchedules) {
  const RunConfig paper = load_run_config(UNIPLANNER_SOURCE_DIR "/launch/configs/paper.yaml", {});
  EXPECT_EQ(paper.gftm.batch_size, 1000);
  EXPECT_EQ(paper.main.batch_size, 196);
  EXPECT_EQ(paper.hftdn.batch_size, 512);
  EXPECT_DOUBLE_EQ(paper.gftm.lr, 2e-3);
  EXPECT_DOUBLE_EQ(paper.main.lr, 2e-4);
  EXPECT_DOUBLE_EQ(paper.hftdn.lr, 1e-4);
  EXPECT_EQ(paper.gftm.epochs, 50);
  EXPECT_EQ(paper.main.epochs, 50);
  EXPECT_EQ(paper.hftdn.epochs, 50);
  EXPECT_EQ(paper.model.d_model, 256);
  const RunConfig quick = load_run_config(UNIPLANNER_SOURCE_DIR "/launch/configs/quickstart.yaml", {});
  EXPECT_EQ(quick.run_dir, "runs/quickstart");
  EXPECT_EQ(quick.dictionary.bin_resolution.size(), 5u);
}

TEST(Config, GameFormerConfigIsGameFormerPlannerAsPublished) {
  const RunConfig gameformer = load_run_config(UNIPLANNER_SOURCE_DIR "/launch/configs/gameformer.yaml", {});
  EXPECT_EQ(gameformer.model.d_model, 256);
  EXPECT_EQ(gameformer.model.heads, 8);
  EXPECT_EQ(gameformer.model.encoder_layers, 3);
  EXPECT_EQ(gameformer.model.ffn_dim, 1024);
  EXPECT_EQ(gameformer.model.decoder_levels, 2);
  EXPECT_FALSE(gameformer.ablation.gftm);
  EXPECT_FALSE(gameformer.ablation.s2d);
  EXPECT_FALSE(gameformer.ablation.hftdn);
  EXPECT_EQ(gameformer.main.epochs, 20);
  EXPECT_EQ(gameformer.main.batch_size, 32);
  EXPECT_DOUBLE_EQ(gameformer.main.lr, 1e-4);
  EXPECT_EQ(gameformer.main.lr_milestones, (std::vector<int64_t>{10, 12, 14, 16, 18}));
  EXPECT_DOUBLE_EQ(gameformer.main.lr_gamma, 0.5);
  EXPECT_DOUBLE_EQ(gameformer.main.grad_clip, 5.0);
}

TEST(Config, OverridesApplyAfterTheFileInOrder) {
  const std::string path = write_yaml("overrides", "gftm:\n  epochs: 3\n  lr_milestones: [1, 2]\n");
  const RunConfig config = load_run_config(
      path, {"gftm.epochs=5", "ablation.s2d=false", "gftm.epochs=6", "main.lr_milestones=[4,9]", "run_dir=runs/x"});
  EXPECT_EQ(config.gftm.epochs, 6);
  EXPECT_EQ(config.gftm.lr_milestones, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(config.main.lr_milestones, (std::vector<int64_t>{4, 9}));
  EXPECT_FALSE(config.ablation.s2d);
  EXPECT_EQ(config.run_dir, "runs/x");
}

TEST(Config, UnknownKeysNameTheFileLineAndTheClosestKey) {
  const std::string path = write_yaml("unknown", "seed: 1\ngftm:\n  epoch: 3\n");
  const std::string error = load_error(path);
  EXPECT_NE(error.find(path + ":3: unknown key 'gftm.epoch'"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean 'gftm.epochs'"), std::string::npos) << error;
  EXPECT_NE(load_error("", {"mian.lr=1"}).find("unknown key 'mian.lr'"), std::string::npos);
  EXPECT_NE(load_error(write_yaml("section", "nosuch:\n  a: 1\n")).find("unknown key 'nosuch.a'"), std::string::npos);
}

TEST(Config, BadValuesSayWhatWasExpected) {
  EXPECT_NE(load_error("", {"main.lr=fast"}).find("key 'main.lr': expected a finite number, got 'fast'"),
            std::string::npos);
  EXPECT_NE(load_error("", {"gftm.batch_size=0"}).find("key 'gftm.batch_size': expected an integer in [1,"),
            std::string::npos);
  EXPECT_NE(load_error("", {"gftm.epochs=2.5"}).find("expected an integer, got '2.5'"), std::string::npos);
  EXPECT_NE(load_error("", {"ablation.gftm=maybe"}).find("expected true or false"), std::string::npos);
  EXPECT_NE(load_error("", {"main.lr=nan"}).find("expected a finite number"), std::string::npos);
  EXPECT_NE(load_error("", {"seed"}).find("expected key=value"), std::string::npos);
  EXPECT_NE(load_error("", {"model.heads=3"}).find("'model.heads': must divide model.d_model"), std::string::npos);
  EXPECT_NE(load_error("", {"main.lr_milestones=[5,2]"}).find("strictly increasing"), std::string::npos);
  EXPECT_NE(load_error("", {"dictionary.bin_resolution=[1,2]"}).find("exactly 5 values"), std::string::npos);
  EXPECT_NE(load_error(write_yaml("list", "gftm:\n  lr: [1, 2]\n")).find("expected a single value, got a list"),
            std::string::npos);
  EXPECT_NE(load_error(write_yaml("null", "seed:\n")).find(":1: key 'seed' has no value"), std::string::npos);
  EXPECT_NE(load_error(write_yaml("syntax", "seed: [1\n")).find("not valid YAML"), std::string::npos);
  EXPECT_NE(load_error("/nonexistent/x.yaml").find("no such configuration file"), std::string::npos);
  EXPECT_NE(
      load_error("", {"dist.non_finite=ignore"}).find("key 'dist.non_finite': expected skip or stop, got 'ignore'"),
      std::string::npos);
  EXPECT_NE(load_error("", {"dist.bucket_bytes=2"}).find("key 'dist.bucket_bytes': expected an integer in [4,"),
            std::string::npos);
  EXPECT_NE(load_error("", {"dist.step_timeout_seconds=-1"})
                .find("key 'dist.step_timeout_seconds': expected a number in [0,"),
            std::string::npos);
  EXPECT_NE(load_error("", {"dist.checksum_every_steps=x"}).find("expected an integer, got 'x'"), std::string::npos);
}

TEST(Config, DataParallelKeysAreInNoPhaseFingerprintButInTheCheckpointedText) {
  const RunConfig config = load_run_config("", {"dist.bucket_bytes=4096", "dist.non_finite=stop"});
  EXPECT_EQ(config.dist.bucket_bytes, 4096);
  EXPECT_EQ(config.dist.non_finite, dist::NonFinitePolicy::kStop);
  EXPECT_NE(canonical_config_text(config).find("dist.non_finite=stop\n"), std::string::npos);
  EXPECT_EQ(run_config_from_canonical_text(canonical_config_text(config), "test").dist.bucket_bytes, 4096);
  const RunConfig defaults = load_run_config("", {});
  for (Stage stage : {Stage::kGftm, Stage::kMain, Stage::kDictionary, Stage::kHftdn})
    EXPECT_EQ(stage_fingerprint(config, stage), stage_fingerprint(defaults, stage)) << stage_name(stage);
}

TEST(Config, CanonicalTextRoundTripsThroughOverrides) {
  RunConfig config = load_run_config("", {"main.lr=0.000123", "seed=99", "hftdn.lr_milestones=[3]"});
  RunConfig copy;
  const std::string text = canonical_config_text(config);
  for (size_t start = 0; start < text.size();) {
    const size_t end = text.find('\n', start);
    apply_override(copy, text.substr(start, end - start));
    start = end + 1;
  }
  EXPECT_EQ(canonical_config_text(copy), text);
  EXPECT_EQ(canonical_config_text(config, {"main"}).find("gftm."), std::string::npos);
  EXPECT_NE(canonical_config_text(config, {"main"}).find("main.lr=0.000123\n"), std::string::npos);
}

// One parser reads overrides and the canonical text; a bad stored line names its source and line.
TEST(Config, CanonicalTextErrorsNameTheSourceAndLine) {
  const std::string text = canonical_config_text(RunConfig{}) + "main.lr=fast\n";
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  try {
    run_config_from_canonical_text(text, "runs/x/final.ckpt");
    FAIL() << "expected a bad value error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "runs/x/final.ckpt: configuration line " + std::to_string(line) +
                                         " 'main.lr=fast': key 'main.lr': expected a finite number, got 'fast'");
  }
  EXPECT_THROW(run_config_from_canonical_text("seed\n", "x"), std::invalid_argument);
}

}  // namespace
}  // namespace up::phases
