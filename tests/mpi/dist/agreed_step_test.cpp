// dist/agreed_step.h under 2 ranks: a step that throws on one rank throws on every rank, the
// failing rank with its own message, the others naming it; nobody is left in a collective.
#include "dist/agreed_step.h"

#include "tests/common/test_world.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace up::dist {
namespace {

using up::testing::test_world;

// The message run_agreed threw on this rank, or "" when it returned.
template <typename Run>
std::string message_of(Run run) {
  try {
    run();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(AgreedStep, ReturnsOnEveryRankWhenNoRankFailed) {
  const Communicator& world = test_world();
  int ran = 0;
  EXPECT_EQ(message_of([&] { run_agreed(world, "counting", [&] { ++ran; }); }), "");
  EXPECT_EQ(ran, 1);
  EXPECT_EQ(message_of([&] { run_on_root_agreed(world, "counting", [&] { ++ran; }); }), "");
  EXPECT_EQ(ran, world.is_root() ? 2 : 1);
}

TEST(AgreedStep, AFailureOnTheLastRankThrowsOnEveryRank) {
  const Communicator& world = test_world();
  const int last = world.size() - 1;
  const std::string message = message_of([&] {
    run_agreed(world, "reading x.npz", [&] {
      if (world.rank() == last) throw std::invalid_argument("x.npz: not a zip archive");
    });
  });
  if (world.rank() == last) EXPECT_EQ(message, "x.npz: not a zip archive");
  else EXPECT_EQ(message, "reading x.npz failed on rank " + std::to_string(last));
  test_world().barrier();  // every rank is still in step
}

TEST(AgreedStep, EveryFailingRankKeepsItsOwnMessage) {
  const Communicator& world = test_world();
  const std::string message = message_of([&] {
    run_agreed(world, "step", [&] { throw std::runtime_error("rank " + std::to_string(world.rank()) + " broke"); });
  });
  EXPECT_EQ(message, "rank " + std::to_string(world.rank()) + " broke");
}

TEST(AgreedStep, ARootOnlyStepThatFailsThrowsOnEveryRank) {
  const Communicator& world = test_world();
  const std::string message = message_of([&] {
    run_on_root_agreed(world, "writing config.txt", [&] { throw std::runtime_error("config.txt: read-only"); });
  });
  EXPECT_EQ(message, world.is_root() ? "config.txt: read-only" : "writing config.txt failed on rank 0");
}

}  // namespace
}  // namespace up::dist
