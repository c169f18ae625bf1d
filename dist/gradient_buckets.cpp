#include "dist/gradient_buckets.h"

#include "core/tensor/random.h"

#include <stdexcept>
#include <string>

namespace up::dist {

BucketPlan plan_gradient_buckets(const ParameterStore& store, int64_t bucket_bytes) {
  if (bucket_bytes <= 0)
    throw std::invalid_argument("plan_gradient_buckets: bucket_bytes must be positive, got " +
                                std::to_string(bucket_bytes));
  BucketPlan plan;
  plan.bucket_of.assign(static_cast<size_t>(store.count()), -1);
  GradientBucket open;
  auto close_open_bucket = [&] {
    if (open.parameter_ids.empty()) return;
    plan.buckets.push_back(std::move(open));
    open = GradientBucket();
  };
  for (int id = store.count() - 1; id >= 0; --id) {
    const ParameterInfo& info = store.info(id);
    if (info.numel == 0) continue;
    if (info.frozen) {  // keep every bucket one contiguous range
      close_open_bucket();
      continue;
    }
    plan.bucket_of[static_cast<size_t>(id)] = static_cast<int>(plan.buckets.size());
    open.parameter_ids.push_back(id);
    open.offset = info.offset;  // walking backwards: the latest parameter starts the range
    open.numel += info.numel;
    plan.numel += info.numel;
    if (open.numel * static_cast<int64_t>(sizeof(float)) >= bucket_bytes) close_open_bucket();
  }
  close_open_bucket();
  return plan;
}

uint64_t layout_fingerprint(const BucketPlan& plan) {
  uint64_t hash = splitmix64(plan.buckets.size());
  for (const GradientBucket& bucket : plan.buckets) {
    hash = splitmix64(hash ^ static_cast<uint64_t>(bucket.numel));
    hash = splitmix64(hash ^ static_cast<uint64_t>(bucket.offset));
    for (int id : bucket.parameter_ids) hash = splitmix64(hash ^ static_cast<uint64_t>(id));
  }
  return hash;
}

}  // namespace up::dist
