// The bucket plan: how the trainable gradients of a ParameterStore are grouped for all-reduce.
//
// Trainable parameters are taken in REVERSE declaration order (backward finishes the last layers
// first) and packed greedily: a bucket is closed once it holds at least its size limit of
// gradient, so a parameter is never split and one larger than the limit is a bucket of its own.
// As in PyTorch DDP, the first bucket's limit is small (first_bucket_bytes, DDP's 1 MiB), so the
// first all-reduce starts early in backward, and every later bucket's is bucket_bytes (DDP's
// bucket_cap_mb, 25 MiB), so the rest of the gradient costs few collectives. The first limit is
// never larger than bucket_bytes. Frozen parameters are in no bucket, and a bucket never spans
// one: every bucket is one contiguous range of the gradient block, so it is all-reduced in place,
// without packing. The plan is a pure function of (store layout, frozen flags, the two limits),
// so every rank builds the same plan; layout_fingerprint() lets ranks prove it.
#pragma once

#include "core/parameter_store.h"

#include <cstdint>
#include <vector>

namespace up::dist {

struct GradientBucket {
  std::vector<int> parameter_ids;  // in reverse declaration order
  int64_t offset = 0;              // first element in the gradient block
  int64_t numel = 0;               // sum of the parameters' numel: the range's length
};

struct BucketPlan {
  std::vector<GradientBucket> buckets;  // launch order: bucket 0 first
  std::vector<int> bucket_of;           // (store.count()) bucket index of a parameter, -1 if frozen
  int64_t numel = 0;                    // trainable elements in all buckets
};

struct BucketSizes {
  int64_t first_bucket_bytes = int64_t{1} << 20;  // DDP's first bucket: 1 MiB
  int64_t bucket_bytes = int64_t{25} << 20;       // DDP's bucket_cap_mb: 25 MiB
};

BucketPlan plan_gradient_buckets(const ParameterStore& store, BucketSizes sizes);

// A 64-bit hash of the plan (bucket count, each bucket's parameter ids and sizes).
uint64_t layout_fingerprint(const BucketPlan& plan);

}  // namespace up::dist
