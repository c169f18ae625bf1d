// The one phase vocabulary: names round-trip (they are checkpoint and file names), an unknown
// name is refused naming where it came from, each phase has its own schedule and stage, and the
// values that seed each phase's streams stay fixed.
#include "phases/phase_model.h"

#include <gtest/gtest.h>

namespace up::phases {
namespace {

TEST(PhaseModel, NamesRoundTrip) {
  for (Phase phase : {Phase::kGftm, Phase::kMain, Phase::kHftdn})
    EXPECT_EQ(phase_from_name(phase_name(phase), "test"), phase);
  EXPECT_EQ(phase_name(Phase::kGftm), "gftm");
  EXPECT_EQ(phase_name(Phase::kMain), "main");
  EXPECT_EQ(phase_name(Phase::kHftdn), "hftdn");
}

TEST(PhaseModel, UnknownNameIsRefusedNamingTheSource) {
  try {
    phase_from_name("dictionary", "runs/x/final.ckpt");
    FAIL() << "expected an unknown phase error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "runs/x/final.ckpt: unknown phase 'dictionary' (known: gftm, main, hftdn)");
  }
}

TEST(PhaseModel, ValuesThatSeedThePhasesStreamsAreFixed) {
  EXPECT_EQ(static_cast<int>(Phase::kGftm), 0);
  EXPECT_EQ(static_cast<int>(Phase::kMain), 1);
  EXPECT_EQ(static_cast<int>(Phase::kHftdn), 2);
}

TEST(PhaseModel, EachPhaseHasItsScheduleAndStage) {
  RunConfig config;
  config.gftm.epochs = 11;
  config.main.epochs = 12;
  config.hftdn.epochs = 13;
  EXPECT_EQ(schedule_of(config, Phase::kGftm).epochs, 11);
  EXPECT_EQ(schedule_of(config, Phase::kMain).epochs, 12);
  EXPECT_EQ(schedule_of(config, Phase::kHftdn).epochs, 13);
  for (Phase phase : {Phase::kGftm, Phase::kMain, Phase::kHftdn})
    EXPECT_EQ(stage_name(stage_of(phase)), phase_name(phase));
  EXPECT_EQ(stage_name(Stage::kDictionary), "dictionary");
}

}  // namespace
}  // namespace up::phases
