// Fault scenarios driven by tests/mpi/launch/watchdog_test.sh and tests/mpi/launch/killed_rank_test.sh.
//
// Each scenario ends the whole MPI job on purpose, so it runs only when the script asks for it
// (UNIPLANNER_FAULT_SCENARIO=<name>); under plain ctest every scenario is skipped and the scripts
// check what matters: how the job ended, how fast, and what it said.
#include "dist/data_parallel.h"
#include "tests/common/small_model.h"
#include "tests/common/test_world.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <string>
#include <thread>

namespace up::dist {
namespace {

using namespace up::testing;

constexpr int64_t kFaultStep = 3;

bool scenario_requested(const std::string& name) {
  const char* requested = std::getenv("UNIPLANNER_FAULT_SCENARIO");
  return requested != nullptr && name == requested;
}

// Trains the small model for 10 steps; at kFaultStep rank 1 calls `fault` inside its compute.
template <typename Fault>
void train_with_fault_on_rank1(double step_timeout_seconds, Fault fault) {
  const Communicator& world = test_world();
  ParameterStore store;
  SmallModel model(store, 7);
  DataParallelConfig config;
  config.step_timeout_seconds = step_timeout_seconds;
  DataParallel dp(world, store, config);
  dp.broadcast_parameters();
  for (int64_t step = 0; step < 10; ++step) {
    const Batch global = batch_for(step, 4 * world.size());
    dp.begin_step(step);
    const float loss = model.forward_backward(rows_of(global, 4 * world.rank(), 4));
    if (step == kFaultStep && world.rank() == 1) fault();
    if (dp.finish_gradients(loss).apply) sgd_step(store, 0.1f);
    dp.end_step();
    std::printf("rank %d finished step %lld\n", world.rank(), static_cast<long long>(step));
    std::fflush(stdout);
  }
}

TEST(FaultScenario, StalledRankIsAbortedByTheWatchdog) {
  if (!scenario_requested("stall")) GTEST_SKIP() << "driven by tests/mpi/launch/watchdog_test.sh";
  const double timeout = std::atof(std::getenv("UNIPLANNER_STEP_TIMEOUT"));
  train_with_fault_on_rank1(timeout, [] { std::this_thread::sleep_for(std::chrono::seconds(120)); });
  ADD_FAILURE() << "the stalled job was not aborted";
}

TEST(FaultScenario, KilledRankEndsTheJob) {
  if (!scenario_requested("kill")) GTEST_SKIP() << "driven by tests/mpi/launch/killed_rank_test.sh";
  train_with_fault_on_rank1(0.0, [] { std::raise(SIGKILL); });  // no watchdog: mpirun must end it
  ADD_FAILURE() << "the job went on after rank 1 died";
}

}  // namespace
}  // namespace up::dist
