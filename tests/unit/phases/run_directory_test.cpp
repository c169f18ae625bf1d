// RunDirectory's paths: a checkpoint's dictionary is its run's RUN_DIR/dictionary.bin, whether the
// checkpoint is RUN_DIR/final.ckpt or one of RUN_DIR/checkpoints/; per-phase names are the phase's.
#include "phases/run_directory.h"

#include <gtest/gtest.h>

namespace up::phases {
namespace {

TEST(RunDirectory, DictionaryNextToAnyCheckpointOfTheRun) {
  const RunDirectory run("runs/r");
  EXPECT_EQ(RunDirectory::dictionary_next_to(run.run_final_checkpoint()), run.dictionary());
  EXPECT_EQ(RunDirectory::dictionary_next_to(run.final_checkpoint(Phase::kHftdn)), run.dictionary());
  EXPECT_EQ(RunDirectory::dictionary_next_to(run.step_checkpoint(Phase::kMain, 40)), run.dictionary());
  EXPECT_EQ(run.dictionary(), "runs/r/dictionary.bin");
}

TEST(RunDirectory, PhasePathsCarryThePhaseName) {
  const RunDirectory run("runs/r");
  EXPECT_EQ(run.final_checkpoint(Phase::kGftm), "runs/r/checkpoints/gftm-final.ckpt");
  EXPECT_EQ(run.step_checkpoint(Phase::kMain, 7), "runs/r/checkpoints/main-step-000000007.ckpt");
  EXPECT_EQ(run.metrics(Phase::kHftdn), "runs/r/metrics/hftdn.jsonl");
}

}  // namespace
}  // namespace up::phases
