#include "core/tensor/tensor_ops.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace up {

AxisView axis_view(const Shape& shape, int axis, const char* where) {
  const int rank = static_cast<int>(shape.size());
  const int normalised = axis < 0 ? axis + rank : axis;
  if (normalised < 0 || normalised >= rank)
    throw std::invalid_argument(std::string(where) + ": axis " + std::to_string(axis) + " is out of range for shape " +
                                shape_string(shape));
  AxisView view;
  view.axis = normalised;
  for (int i = 0; i < normalised; ++i) view.outer *= shape[i];
  view.extent = shape[normalised];
  for (int i = normalised + 1; i < rank; ++i) view.inner *= shape[i];
  return view;
}

namespace {

void copy_run(float* to, const float* from, int64_t count) {
  if (count > 0) std::memcpy(to, from, static_cast<size_t>(count) * sizeof(float));
}

// Checks the index list of gather against x's (outer, A) view; returns K.
int64_t gather_count(const AxisView& view, const std::vector<int64_t>& indices) {
  const int64_t n = static_cast<int64_t>(indices.size());
  if (view.outer == 0 || n % view.outer != 0)
    throw std::invalid_argument("gather: " + std::to_string(n) + " indices do not divide into " +
                                std::to_string(view.outer) + " rows before the axis");
  for (int64_t i = 0; i < n; ++i)
    if (indices[i] < 0 || indices[i] >= view.extent)
      throw std::out_of_range("gather: index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
                              " is outside [0, " + std::to_string(view.extent) + ")");
  return n / view.outer;
}

}  // namespace

Tensor concat(const std::vector<const Tensor*>& parts, int axis) {
  if (parts.empty()) throw std::invalid_argument("concat: no tensors");
  const AxisView first = axis_view(parts[0]->shape(), axis, "concat");
  Shape out_shape = parts[0]->shape();
  out_shape[first.axis] = 0;
  for (size_t k = 0; k < parts.size(); ++k) {
    Shape expected = parts[0]->shape();
    expected[first.axis] = -1;
    check_shape(*parts[k], expected, "concat", "part " + std::to_string(k));
    out_shape[first.axis] += parts[k]->dim(first.axis);
  }
  Tensor y = Tensor::uninitialized(out_shape);                  // the parts tile it exactly
  const int64_t out_run = out_shape[first.axis] * first.inner;  // floats per outer row of y
  int64_t offset = 0;                                           // within an outer row of y
  for (const Tensor* part : parts) {
    const int64_t run = part->dim(first.axis) * first.inner;
    for (int64_t o = 0; o < first.outer; ++o) copy_run(y.data() + o * out_run + offset, part->data() + o * run, run);
    offset += run;
  }
  return y;
}

std::vector<Tensor> concat_backward(const Tensor& dy, const std::vector<int64_t>& extents, int axis) {
  const AxisView view = axis_view(dy.shape(), axis, "concat_backward");
  int64_t total = 0;
  for (int64_t e : extents) total += e;
  if (total != view.extent)
    throw std::invalid_argument("concat_backward: parts sum to " + std::to_string(total) + " along axis " +
                                std::to_string(axis) + ", dy is " + shape_string(dy.shape()));
  std::vector<Tensor> grads;
  int64_t offset = 0;
  for (int64_t extent : extents) {
    grads.push_back(slice(dy, view.axis, offset, offset + extent));
    offset += extent;
  }
  return grads;
}

Tensor slice(const Tensor& x, int axis, int64_t start, int64_t end) {
  const AxisView view = axis_view(x.shape(), axis, "slice");
  if (start < 0 || end < start || end > view.extent)
    throw std::out_of_range("slice: [" + std::to_string(start) + ", " + std::to_string(end) + ") is outside axis " +
                            std::to_string(axis) + " of " + shape_string(x.shape()));
  Shape out_shape = x.shape();
  out_shape[view.axis] = end - start;
  Tensor y(out_shape);
  const int64_t run = (end - start) * view.inner;
  for (int64_t o = 0; o < view.outer; ++o)
    copy_run(y.data() + o * run, x.data() + (o * view.extent + start) * view.inner, run);
  return y;
}

Tensor slice_backward(const Tensor& dy, const Shape& input_shape, int axis, int64_t start) {
  const AxisView view = axis_view(input_shape, axis, "slice_backward");
  Shape expected = input_shape;
  expected[view.axis] = -1;
  check_shape(dy, expected, "slice_backward", "dy");
  const int64_t length = dy.dim(view.axis);
  if (start < 0 || start + length > view.extent)
    throw std::out_of_range("slice_backward: slice does not fit " + shape_string(input_shape));
  Tensor dx(input_shape);
  const int64_t run = length * view.inner;
  for (int64_t o = 0; o < view.outer; ++o)
    copy_run(dx.data() + (o * view.extent + start) * view.inner, dy.data() + o * run, run);
  return dx;
}

Tensor gather(const Tensor& x, int axis, const std::vector<int64_t>& indices) {
  const AxisView view = axis_view(x.shape(), axis, "gather");
  const int64_t count = gather_count(view, indices);
  Shape out_shape = x.shape();
  out_shape[view.axis] = count;
  Tensor y(out_shape);
  for (int64_t o = 0; o < view.outer; ++o)
    for (int64_t k = 0; k < count; ++k)
      copy_run(y.data() + (o * count + k) * view.inner,
               x.data() + (o * view.extent + indices[o * count + k]) * view.inner, view.inner);
  return y;
}

Tensor gather_backward(const Tensor& dy, const Shape& input_shape, int axis, const std::vector<int64_t>& indices) {
  const AxisView view = axis_view(input_shape, axis, "gather_backward");
  const int64_t count = gather_count(view, indices);
  Shape expected = input_shape;
  expected[view.axis] = count;
  check_shape(dy, expected, "gather_backward", "dy");
  Tensor dx(input_shape);
  for (int64_t o = 0; o < view.outer; ++o)
    for (int64_t k = 0; k < count; ++k) {
      float* to = dx.data() + (o * view.extent + indices[o * count + k]) * view.inner;
      const float* from = dy.data() + (o * count + k) * view.inner;
      for (int64_t i = 0; i < view.inner; ++i) to[i] += from[i];
    }
  return dx;
}

}  // namespace up
