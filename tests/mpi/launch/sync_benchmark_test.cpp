// launch/sync_benchmark.h under 2 ranks: it times the trainer's gradient sync on the store's own
// bucket plan and a raw all-reduce of the same bytes.
#include "launch/sync_benchmark.h"

#include "tests/common/test_world.h"

#include <gtest/gtest.h>

namespace up::launch {
namespace {

using up::testing::test_world;

TEST(SyncBandwidth, TimesTheTrainerPathAndARawAllreduceOfTheSameBytes) {
  const dist::Communicator& world = test_world();
  ParameterStore store;  // 4 + 12 + 1001 + 7 trainable floats; "frozen.w" is frozen
  for (auto [name, shape] : std::vector<std::pair<const char*, Shape>>{
           {"a.w", {4}}, {"a.b", {3, 4}}, {"frozen.w", {5, 3}}, {"c.w", {1001}}, {"c.b", {7}}})
    store.declare(name, shape);
  store.set_frozen("frozen", true);
  const dist::GradientSyncConfig config{.bucket_bytes = 100};
  const SyncBandwidth measured = measure_sync_bandwidth(world, store, config, 5);
  EXPECT_EQ(measured.bytes, int64_t{(4 + 12 + 1001 + 7) * 4});
  // Greedy 100-byte buckets in reverse declaration order: {c.b 28 B, c.w 4004 B}, {a.b 48 B, a.w 16 B}.
  EXPECT_EQ(measured.buckets, 2);
  EXPECT_GT(measured.trainer_seconds, 0.0);
  EXPECT_GT(measured.raw_seconds, 0.0);
  EXPECT_GT(measured.efficiency(), 0.0);
}

}  // namespace
}  // namespace up::launch
