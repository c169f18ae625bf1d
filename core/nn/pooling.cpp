#include "core/nn/pooling.h"

#include "core/tensor/tensor_ops.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace up {

namespace {

// The pooled output shape: the input shape without the axis.
Shape pooled_shape(const Shape& shape, int axis) {
  Shape out = shape;
  out.erase(out.begin() + axis);
  return out;
}

void check_pool_mask(const Mask& mask, const Shape& shape, int axis, const char* where) {
  if (mask.empty()) return;
  check_mask_shape(mask, Shape(shape.begin(), shape.begin() + axis + 1), where);
}

bool is_ignored(const Mask& mask, int64_t position) { return !mask.empty() && mask.ignored(position); }

void check_dy(const Tensor& dy, const Shape& input_shape, int axis, const char* where) {
  check_shape(dy, pooled_shape(input_shape, axis), where, "dy");
}

}  // namespace

Tensor max_pool_forward(const Tensor& x, int axis, const Mask& mask, MaxPoolCache* cache) {
  const AxisView view = axis_view(x.shape(), axis, "max_pool");
  check_pool_mask(mask, x.shape(), view.axis, "max_pool");
  Tensor y = Tensor::uninitialized(pooled_shape(x.shape(), view.axis));  // every row written
  std::vector<int64_t> argmax(static_cast<size_t>(view.outer * view.inner), -1);
  for (int64_t o = 0; o < view.outer; ++o) {
    float* out = y.data() + o * view.inner;
    int64_t* chosen = argmax.data() + o * view.inner;
    int64_t first = 0;  // the first position not ignored starts the maximum
    while (first < view.extent && is_ignored(mask, o * view.extent + first)) ++first;
    if (first == view.extent) {  // fully masked row: y = 0, no argmax
      std::fill_n(out, view.inner, 0.0f);
      continue;
    }
    std::copy_n(x.data() + (o * view.extent + first) * view.inner, view.inner, out);
    std::fill_n(chosen, view.inner, first);
    for (int64_t a = first + 1; a < view.extent; ++a) {
      if (is_ignored(mask, o * view.extent + a)) continue;
      const float* in = x.data() + (o * view.extent + a) * view.inner;
      for (int64_t i = 0; i < view.inner; ++i) {  // strictly greater: ties keep the first
        const bool greater = in[i] > out[i];
        out[i] = greater ? in[i] : out[i];
        chosen[i] = greater ? a : chosen[i];
      }
    }
  }
  if (cache) *cache = MaxPoolCache{x.shape(), view.axis, std::move(argmax)};
  return y;
}

Tensor max_pool_backward(const Tensor& dy, const MaxPoolCache& cache) {
  check_dy(dy, cache.input_shape, cache.axis, "max_pool_backward");
  const AxisView view = axis_view(cache.input_shape, cache.axis, "max_pool_backward");
  // dx[o, argmax, i] = dy[o, i]
  Tensor dx(cache.input_shape);
  for (int64_t o = 0; o < view.outer; ++o)
    for (int64_t i = 0; i < view.inner; ++i) {
      const int64_t a = cache.argmax[static_cast<size_t>(o * view.inner + i)];
      if (a >= 0) dx[(o * view.extent + a) * view.inner + i] = dy[o * view.inner + i];
    }
  return dx;
}

Tensor mean_pool_forward(const Tensor& x, int axis, const Mask& mask, MeanPoolCache* cache) {
  const AxisView view = axis_view(x.shape(), axis, "mean_pool");
  check_pool_mask(mask, x.shape(), view.axis, "mean_pool");
  Tensor y(pooled_shape(x.shape(), view.axis));
  std::vector<float> inv_count(static_cast<size_t>(view.outer), 0.0f);
  for (int64_t o = 0; o < view.outer; ++o) {
    float* out = y.data() + o * view.inner;
    int64_t count = 0;
    for (int64_t a = 0; a < view.extent; ++a) {
      if (is_ignored(mask, o * view.extent + a)) continue;
      ++count;
      const float* in = x.data() + (o * view.extent + a) * view.inner;
      for (int64_t i = 0; i < view.inner; ++i) out[i] += in[i];
    }
    if (count == 0) continue;  // fully masked row: y = 0
    inv_count[static_cast<size_t>(o)] = 1.0f / static_cast<float>(count);
    for (int64_t i = 0; i < view.inner; ++i) out[i] *= inv_count[static_cast<size_t>(o)];
  }
  if (cache) *cache = MeanPoolCache{x.shape(), view.axis, mask, std::move(inv_count)};
  return y;
}

Tensor mean_pool_backward(const Tensor& dy, const MeanPoolCache& cache) {
  check_dy(dy, cache.input_shape, cache.axis, "mean_pool_backward");
  const AxisView view = axis_view(cache.input_shape, cache.axis, "mean_pool_backward");
  // dx[o, a, i] = dy[o, i] / #unmasked for every unmasked a
  Tensor dx(cache.input_shape);
  for (int64_t o = 0; o < view.outer; ++o) {
    const float scale = cache.inv_count[static_cast<size_t>(o)];
    const float* g = dy.data() + o * view.inner;
    for (int64_t a = 0; a < view.extent; ++a) {
      if (is_ignored(cache.mask, o * view.extent + a)) continue;
      float* out = dx.data() + (o * view.extent + a) * view.inner;
      for (int64_t i = 0; i < view.inner; ++i) out[i] = g[i] * scale;
    }
  }
  return dx;
}

}  // namespace up
