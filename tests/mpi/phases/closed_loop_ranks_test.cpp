// Scenarios spread over 2 ranks give exactly the scores of one process running them all, and every
// rank ends with the full table.
#include "dist/communicator.h"
#include "phases/closed_loop_evaluation.h"

#include <gtest/gtest.h>

namespace up::phases {
namespace {

TEST(ClosedLoopRanks, TwoRanksMatchOneProcess) {
  const dist::Communicator world;
  ASSERT_EQ(world.size(), 2) << "run under mpirun -np 2";
  const dist::Communicator alone(dist::Communicator::Mode::kSingleProcess);
  const SplitOptions options{"synth-random", 1, 1, 5, {}, {}};
  const auto split = build_split(options, world);
  const PlannerFactory idm = [] { return sim::make_rule_based_planner("idm"); };
  sim::SimulationConfig reactive;
  reactive.agents = sim::AgentMode::kReactive;
  const ClosedLoopResult spread = run_closed_loop(split, idm, reactive, world);
  const ClosedLoopResult local = run_closed_loop(split, idm, reactive, alone);
  ASSERT_EQ(spread.metrics.size(), local.metrics.size());
  for (size_t i = 0; i < local.metrics.size(); ++i) {
    EXPECT_EQ(spread.metrics[i].scenario, local.metrics[i].scenario);
    EXPECT_DOUBLE_EQ(spread.metrics[i].score, local.metrics[i].score) << local.metrics[i].scenario;
    EXPECT_DOUBLE_EQ(spread.metrics[i].progress_along_route, local.metrics[i].progress_along_route);
    EXPECT_DOUBLE_EQ(spread.metrics[i].ttc_within_bound, local.metrics[i].ttc_within_bound);
  }
  EXPECT_DOUBLE_EQ(spread.simulated_seconds, local.simulated_seconds);
  EXPECT_EQ(spread.ranks, 2);
}

}  // namespace
}  // namespace up::phases
