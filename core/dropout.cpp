#include "core/dropout.h"

#include "core/random.h"

#include <stdexcept>

namespace up {

namespace {

uint64_t fnv1a(const std::string& text) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) hash = (hash ^ c) * 0x100000001b3ULL;
  return hash;
}

}  // namespace

Dropout::Dropout(const std::string& name, DropoutConfig config)
    : name_(name), config_(config), stream_(fnv1a(name)) {
  if (!(config.p >= 0.0f && config.p <= 1.0f))
    throw std::invalid_argument(name + ": dropout p must be in [0, 1], got " +
                                std::to_string(config.p));
}

void Dropout::apply_mask(Tensor& values, uint64_t key) const {
  const float p = config_.p;
  const float scale = p < 1.0f ? 1.0f / (1.0f - p) : 0.0f;
  float* v = values.data();
  for (int64_t i = 0; i < values.numel(); ++i)
    v[i] = counter_uniform(key, static_cast<uint64_t>(i)) >= p ? v[i] * scale : 0.0f;
}

void Dropout::forward_inplace(Tensor& x, const DropoutStep& step, DropoutCache* cache) const {
  const bool is_active = active(step);
  const uint64_t call = splitmix64(stream_ ^ splitmix64(step.invocation));  // layer and call
  const uint64_t key = splitmix64(step.seed ^ splitmix64(step.step ^ call));
  if (is_active) apply_mask(x, key);
  if (cache) *cache = DropoutCache{.active = is_active, .key = key, .shape = x.shape()};
}

void Dropout::backward_inplace(Tensor& dy, const DropoutCache& cache) const {
  if (dy.shape() != cache.shape)
    throw std::invalid_argument(name_ + ": dy " + shape_string(dy.shape()) +
                                " does not match the forward shape " + shape_string(cache.shape));
  if (cache.active) apply_mask(dy, cache.key);
}

Tensor Dropout::forward(const Tensor& x, const DropoutStep& step, DropoutCache* cache) const {
  Tensor y = x;
  forward_inplace(y, step, cache);
  return y;
}

Tensor Dropout::backward(const Tensor& dy, const DropoutCache& cache) const {
  Tensor dx = dy;
  backward_inplace(dx, cache);
  return dx;
}

}  // namespace up
