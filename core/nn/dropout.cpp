#include "core/nn/dropout.h"

#include "core/tensor/random.h"

#include <cmath>
#include <stdexcept>

namespace up {

namespace {

uint64_t fnv1a(const std::string& text) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) hash = (hash ^ c) * 0x100000001b3ULL;
  return hash;
}

// Wellons' lowbias32: a 32-bit integer hash of two multiplies (vectorises as 32-bit lanes).
inline uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// 32 random bits for draw `counter` under `key`: two draws of 16 bits each.
inline uint32_t draw_bits(uint32_t counter, uint32_t key_lo, uint32_t key_hi) {
  return mix32(mix32(counter ^ key_lo) + key_hi);
}

// Elements are handled in blocks of 2·kDrawsPerBlock: draw k of block b (counter b·kDrawsPerBlock
// + k) gives element k its low 16 bits and element kDrawsPerBlock + k its high 16 bits, so both
// halves of a block are contiguous runs and the loop vectorises.
constexpr int64_t kDrawsPerBlock = 16;
constexpr int64_t kBlock = 2 * kDrawsPerBlock;

}  // namespace

Dropout::Dropout(const std::string& name, DropoutConfig config) : name_(name), config_(config), stream_(fnv1a(name)) {
  if (!(config.p >= 0.0f && config.p <= 1.0f))
    throw std::invalid_argument(name + ": dropout p must be in [0, 1], got " + std::to_string(config.p));
}

void Dropout::apply_mask(float* values, int64_t first, int64_t count, uint64_t key) const {
  const float p = config_.p;
  const float scale = p < 1.0f ? 1.0f / (1.0f - p) : 0.0f;
  // keep when the 16-bit draw u satisfies u >= threshold: P(keep) = 1 − threshold / 2^16
  const uint32_t threshold = static_cast<uint32_t>(std::lround(static_cast<double>(p) * 65536.0));
  const uint32_t key_lo = static_cast<uint32_t>(key), key_hi = static_cast<uint32_t>(key >> 32);
  const auto one_element = [&](int64_t i) {
    const int64_t block = i / kBlock * kBlock, r = i - block;
    const uint32_t bits = draw_bits(static_cast<uint32_t>(block / 2 + r % kDrawsPerBlock), key_lo, key_hi);
    const uint32_t draw = r < kDrawsPerBlock ? (bits & 0xffffU) : (bits >> 16);
    float& x = values[i - first];
    x = draw >= threshold ? x * scale : 0.0f;
  };
  const int64_t end = first + count;
  int64_t i = first;
  for (; i < end && i % kBlock != 0; ++i) one_element(i);  // up to the first block boundary
  for (; i + kBlock <= end; i += kBlock) {                 // whole blocks, vectorised
    float* low = values + (i - first);
    float* high = low + kDrawsPerBlock;
    const uint32_t counter = static_cast<uint32_t>(i / 2);
    for (int64_t k = 0; k < kDrawsPerBlock; ++k) {
      const uint32_t bits = draw_bits(counter + static_cast<uint32_t>(k), key_lo, key_hi);
      low[k] = (bits & 0xffffU) >= threshold ? low[k] * scale : 0.0f;
      high[k] = (bits >> 16) >= threshold ? high[k] * scale : 0.0f;
    }
  }
  for (; i < end; ++i) one_element(i);  // a partial last block
}

DropoutCache Dropout::plan(const DropoutStep& step, const Shape& shape) const {
  const uint64_t call = splitmix64(stream_ ^ splitmix64(step.invocation));  // layer and call
  const uint64_t key = splitmix64(step.seed ^ splitmix64(step.step ^ call));
  return DropoutCache{.active = active(step), .key = key, .shape = shape};
}

void Dropout::apply_to_range(float* values, int64_t first, int64_t count, const DropoutCache& cache) const {
  if (cache.active) apply_mask(values, first, count, cache.key);
}

void Dropout::forward_inplace(Tensor& x, const DropoutStep& step, DropoutCache* cache) const {
  const DropoutCache planned = plan(step, x.shape());
  if (planned.active) apply_mask(x.data(), 0, x.numel(), planned.key);
  if (cache) *cache = planned;
}

void Dropout::backward_inplace(Tensor& dy, const DropoutCache& cache) const {
  if (dy.shape() != cache.shape)
    throw std::invalid_argument(name_ + ": dy " + shape_string(dy.shape()) + " does not match the forward shape " +
                                shape_string(cache.shape));
  if (cache.active) apply_mask(dy.data(), 0, dy.numel(), cache.key);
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
