// The bucket plan: how the trainable gradients of a ParameterStore are grouped for all-reduce.
//
// Trainable parameters are taken in REVERSE declaration order (backward finishes the last layers
// first) and packed greedily: a bucket is closed once it holds at least bucket_bytes of gradient,
// so a parameter is never split and one larger than bucket_bytes is a bucket of its own. Frozen
// parameters are in no bucket, and a bucket never spans one: every bucket is one contiguous
// range of the gradient block, so it is all-reduced in place, without packing. The plan is a
// pure function of (store layout, frozen flags, bucket_bytes), so every rank builds the same
// plan; layout_fingerprint() lets ranks prove it.
#pragma once

#include "core/tensor/parameter_store.h"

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

BucketPlan plan_gradient_buckets(const ParameterStore& store, int64_t bucket_bytes);

// A 64-bit hash of the plan (bucket count, each bucket's parameter ids and sizes).
uint64_t layout_fingerprint(const BucketPlan& plan);

}  // namespace up::dist
