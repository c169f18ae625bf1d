// Bucketed overlapped all-reduce (dist/gradient_sync.h) against closed forms, under 2 ranks.
#include "dist/gradient_sync.h"

#include "tests/common/test_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

namespace up::dist {
namespace {

using up::testing::test_world;

// Parameters of odd sizes; "frozen.w" is frozen. Declaration order = forward order.
ParameterStore odd_store() {
  ParameterStore store;
  for (auto [name, shape] : std::vector<std::pair<const char*, Shape>>{{"a.w", {1}},
                                                                       {"a.b", {3}},
                                                                       {"frozen.w", {5, 3}},
                                                                       {"b.w", {17, 59}},
                                                                       {"b.b", {17}},
                                                                       {"c.w", {1001}},
                                                                       {"c.b", {7}}})
    store.declare(name, shape);
  store.set_frozen("frozen", true);
  return store;
}

// grad[i] of parameter id on rank r = (r + 1) * (id + 1) + i % 11; frozen grads are -1.
void fill_grads(ParameterStore& store, int rank) {
  for (int id = 0; id < store.count(); ++id) {
    float* g = store.grad(id);
    for (int64_t i = 0; i < store.info(id).numel; ++i)
      g[i] = store.is_frozen(id) ? -1.0f : static_cast<float>((rank + 1) * (id + 1) + i % 11);
  }
}

// Backward in reverse declaration order, with a little "compute" between layers.
void report_all_ready(ParameterStore& store, std::chrono::microseconds compute) {
  for (int id = store.count() - 1; id >= 0; --id) {
    if (compute.count() > 0) std::this_thread::sleep_for(compute);
    if (!store.is_frozen(id)) store.gradient_ready(id);
  }
}

void expect_sum_over_ranks(const ParameterStore& store, int world, float scale) {
  const float ranks_sum = static_cast<float>(world * (world + 1) / 2);
  for (int id = 0; id < store.count(); ++id) {
    const float* g = store.grads().data() + store.info(id).offset;
    for (int64_t i = 0; i < store.info(id).numel; ++i) {
      const float expected =
          store.is_frozen(id) ? -1.0f
                              : scale * (ranks_sum * static_cast<float>(id + 1) + static_cast<float>(world * (i % 11)));
      ASSERT_FLOAT_EQ(g[i], expected) << store.info(id).name << "[" << i << "]";
    }
  }
}

TEST(GradientSync, SumOfOddSizesInManyBucketsLeavesFrozenAlone) {
  const Communicator& world = test_world();
  for (int64_t bucket_bytes : {int64_t{4}, int64_t{100}, int64_t{5000}, int64_t{1} << 20}) {
    for (ReductionEngine engine : {ReductionEngine::kReductionThread, ReductionEngine::kNonblocking}) {
      ParameterStore store = odd_store();
      GradientSync sync(world, store, {.bucket_bytes = bucket_bytes, .engine = engine, .scale = 1.0f});
      for (int step = 0; step < 3; ++step) {
        sync.begin_backward();
        fill_grads(store, world.rank());
        report_all_ready(store, std::chrono::microseconds(0));
        const SyncAgreement agreement = sync.finish(1.0f);
        EXPECT_TRUE(agreement.all_finite());
        expect_sum_over_ranks(store, world.size(), 1.0f);
      }
      // The plan: frozen excluded, reverse order, every trainable parameter in exactly one bucket.
      const BucketPlan& plan = sync.plan();
      EXPECT_EQ(plan.numel, store.trainable_numel());
      EXPECT_EQ(plan.bucket_of[2], -1);
      EXPECT_EQ(plan.buckets.front().parameter_ids.front(), store.count() - 1);
      if (bucket_bytes == 4) {
        EXPECT_EQ(plan.buckets.size(), 6u);
      }
      if (bucket_bytes == int64_t{1} << 20) {
        EXPECT_EQ(plan.buckets.size(), 2u);  // split only by the frozen parameter
      }
    }
  }
}

TEST(GradientSync, DefaultScaleIsOneOverWorldSize) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 100});
  sync.begin_backward();
  fill_grads(store, world.rank());
  report_all_ready(store, std::chrono::microseconds(0));
  sync.finish(0.0f);
  expect_sum_over_ranks(store, world.size(), 1.0f / static_cast<float>(world.size()));
}

void expect_reductions_complete_during_backward(ReductionEngine engine, const char* name) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync overlapped(world, store, {.bucket_bytes = 100, .engine = engine, .scale = 1.0f});
  int best_completed = 0;
  for (int step = 0; step < 6; ++step) {  // step 0 learns how often each parameter reports
    world.barrier();                      // start backward together, as the previous step's reduction does in training
    overlapped.begin_backward();
    fill_grads(store, world.rank());
    report_all_ready(store, std::chrono::microseconds(1000));
    // Every rank has now started every bucket but the last; after 2 ms more of "backward" those
    // must be reduced without waiting for finish(). The barrier takes out the ranks' drift: in
    // this VM one rank's sleeps can run 5-7 ms late per step (an idle core wakes slowly), and a
    // rank that is ahead cannot see a bucket reduced before the other rank has started it.
    world.barrier();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    overlapped.finish(0.0f);
    expect_sum_over_ranks(store, world.size(), 1.0f);
    const GradientSyncStats& stats = overlapped.stats();
    if (step == 0) {
      EXPECT_EQ(stats.started_during_backward, 0);  // learning step: all start in finish()
      continue;
    }
    // Every bucket but the last, which backward readies at its very end and finish() starts.
    EXPECT_EQ(stats.started_during_backward, stats.buckets - 1);
    best_completed = std::max(best_completed, stats.completed_before_finish);
  }
  std::printf(
      "%s, rank %d: %d buckets, all but the last started during backward, best step had %d "
      "reduced before finish\n",
      name, world.rank(), overlapped.stats().buckets, best_completed);
  // A scheduling hiccup may spoil a step, but not all five.
  EXPECT_EQ(best_completed, overlapped.stats().buckets - 1) << name;
}

TEST(GradientSync, ReductionThreadCompletesBucketsDuringBackward) {
  expect_reductions_complete_during_backward(ReductionEngine::kReductionThread, "reduction thread");
}

TEST(GradientSync, NonblockingEngineCompletesBucketsDuringBackward) {
  expect_reductions_complete_during_backward(ReductionEngine::kNonblocking, "nonblocking");
}

// Rank 1's backward stalls for 300 ms while rank 0's reduction thread holds its first bucket. That thread must wait for rank 1 without spinning inside MPI (the core is the training
// thread's): its CPU time over the step stays a small fraction of the stall. A spinning thread
// takes most of a core for the whole stall.
TEST(GradientSync, ReductionThreadWaitsForALateRankWithoutSpinning) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 100, .scale = 1.0f});
  constexpr auto stall = std::chrono::milliseconds(300);
  for (int step = 0; step < 2; ++step) {  // step 0 learns how often each parameter reports
    world.barrier();
    sync.begin_backward();
    fill_grads(store, world.rank());
    if (step == 1 && world.rank() == 1) std::this_thread::sleep_for(stall);
    report_all_ready(store, std::chrono::microseconds(0));
    // The rest of rank 0's backward: the reduction thread, not finish(), takes the first bucket.
    if (step == 1 && world.rank() == 0) std::this_thread::sleep_for(stall / 6);
    sync.finish(0.0f);
    expect_sum_over_ranks(store, world.size(), 1.0f);
  }
  if (world.rank() != 0) return;
  EXPECT_EQ(sync.stats().started_during_backward, sync.stats().buckets - 1);  // the last: in finish()
  const double stall_seconds = std::chrono::duration<double>(stall).count();
  EXPECT_LT(sync.stats().helper_cpu_seconds, 0.1 * stall_seconds)
      << "the reduction thread used " << sync.stats().helper_cpu_seconds << " s of CPU waiting " << stall_seconds
      << " s for rank 1";
}

TEST(GradientSync, WithoutOverlapEveryBucketStartsInFinish) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 100, .overlap = false, .scale = 1.0f});
  for (int step = 0; step < 2; ++step) {
    sync.begin_backward();
    fill_grads(store, world.rank());
    report_all_ready(store, std::chrono::microseconds(0));
    sync.finish(0.0f);
  }
  EXPECT_EQ(sync.stats().started_during_backward, 0);
  EXPECT_EQ(sync.stats().completed_before_finish, 0);
  expect_sum_over_ranks(store, world.size(), 1.0f);
}

TEST(GradientSync, GradientWrittenAfterItsBucketStartedIsRefusedOnEveryRankThenRelearned) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 4, .scale = 1.0f});
  const int last = store.count() - 1;  // "c.b", the first bucket to start
  for (int step = 0; step < 4; ++step) {
    sync.begin_backward();
    fill_grads(store, world.rank());
    if (step == 1 && world.rank() == 1) {
      // Rank 1 reports c.b, then accumulates into it again (a layer used twice) and reports again.
      store.gradient_ready(last);
      for (int64_t i = 0; i < store.info(last).numel; ++i) store.grad(last)[i] += 100.0f;
    }
    report_all_ready(store, std::chrono::microseconds(0));
    if (step == 1) {
      try {
        sync.finish(0.0f);
        ADD_FAILURE() << "rank " << world.rank() << ": the late gradient was not agreed";
      } catch (const LateGradientError& e) {
        EXPECT_NE(std::string(e.what()).find("'c.b'"), std::string::npos) << e.what();
      }
      continue;
    }
    sync.finish(0.0f);                                 // steps 2, 3: rank 1 waits for a second report that never comes
    expect_sum_over_ranks(store, world.size(), 1.0f);  // and so starts c.b in finish(): correct
  }
}

TEST(GradientSync, FrozenParameterSplitsBucketsIntoContiguousRanges) {
  ParameterStore store = odd_store();  // "frozen.w" (id 2) sits between a.b and b.w
  const BucketPlan plan = plan_gradient_buckets(store, int64_t{1} << 20);
  ASSERT_EQ(plan.buckets.size(), 2u);  // {c.b, c.w, b.b, b.w} and {a.b, a.w}
  for (const GradientBucket& bucket : plan.buckets) {
    int64_t covered = 0;
    for (int id : bucket.parameter_ids) {
      EXPECT_GE(store.info(id).offset, bucket.offset);
      EXPECT_LE(store.info(id).offset + store.info(id).numel, bucket.offset + bucket.numel);
      covered += store.info(id).numel;
    }
    EXPECT_EQ(covered, bucket.numel);
  }
  EXPECT_EQ(plan.buckets[1].offset, 0);
}

TEST(GradientSync, NonFiniteLossAndGradientAreAgreedByAllRanks) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 100, .scale = 1.0f});
  sync.begin_backward();
  fill_grads(store, world.rank());
  if (world.rank() == 0) store.grad(0)[0] = std::numeric_limits<float>::infinity();
  report_all_ready(store, std::chrono::microseconds(0));
  const float loss = world.rank() == 1 ? std::nanf("") : 1.0f;
  const SyncAgreement agreement = sync.finish(loss);
  EXPECT_FALSE(agreement.all_finite());
  EXPECT_EQ(agreement.ranks_with_non_finite_loss, std::vector<int>{1});
  EXPECT_EQ(agreement.ranks_with_non_finite_gradient, std::vector<int>{0});  // agreed by both ranks
}

// The scaling pass (default 1 / world, before each bucket's all-reduce) finds a NaN anywhere in
// any bucket, names the rank it was on, and takes large finite values (at the edge of the
// exponent range, whose SUM of 2 would overflow without the division) as finite.
TEST(GradientSync, ScalingPassFindsNonFiniteGradientsInEveryBucket) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  GradientSync sync(world, store, {.bucket_bytes = 100});
  const int64_t last = store.info(5).numel - 1;  // c.w, the first bucket reduced
  for (int id : {5, 3, 0}) {                     // a NaN in the first, a middle and the last bucket
    sync.begin_backward();
    fill_grads(store, world.rank());
    store.grad(5)[last] = std::numeric_limits<float>::max() * 0.75f;
    if (world.rank() == 1) store.grad(id)[store.info(id).numel - 1] = std::nanf("");
    report_all_ready(store, std::chrono::microseconds(0));
    const SyncAgreement agreement = sync.finish(1.0f);
    EXPECT_EQ(agreement.ranks_with_non_finite_gradient, std::vector<int>{1}) << store.info(id).name;
    EXPECT_TRUE(agreement.ranks_with_non_finite_loss.empty());
  }
  sync.begin_backward();
  fill_grads(store, world.rank());
  store.grad(5)[last] = std::numeric_limits<float>::max() * 0.75f;
  report_all_ready(store, std::chrono::microseconds(0));
  EXPECT_TRUE(sync.finish(1.0f).all_finite());
  EXPECT_FLOAT_EQ(store.grad(5)[last], std::numeric_limits<float>::max() * 0.75f);  // halves, summed
}

TEST(GradientSync, RanksWithDifferentFrozenSetsAreRefused) {
  const Communicator& world = test_world();
  ParameterStore store = odd_store();
  if (world.rank() == 1) store.set_frozen("b", true);
  GradientSync sync(world, store, {.bucket_bytes = 100});
  EXPECT_THROW(sync.begin_backward(), std::runtime_error);
}

}  // namespace
}  // namespace up::dist
