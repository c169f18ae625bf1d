#include "core/tensor/tensor.h"

#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace up {

std::string shape_string(const Shape& shape) {
  std::ostringstream out;
  out << '(';
  for (size_t i = 0; i < shape.size(); ++i) out << (i ? ", " : "") << shape[i];
  out << ')';
  return out.str();
}

int64_t shape_numel(const Shape& shape) {
  int64_t n = 1;
  for (int64_t extent : shape) {
    if (extent < 0) throw std::invalid_argument("negative extent in shape " + shape_string(shape));
    n *= extent;
  }
  return n;
}

Tensor::Tensor(Shape shape, float fill)
    : shape_(std::move(shape)), data_(static_cast<size_t>(shape_numel(shape_)), fill) {}

Tensor Tensor::uninitialized(Shape shape) {
  Tensor t;
  t.data_.resize(static_cast<size_t>(shape_numel(shape)));  // default-initialised: no fill
  t.shape_ = std::move(shape);
  return t;
}

Tensor::Tensor(Shape shape, std::vector<float> values) : shape_(std::move(shape)), data_(values.begin(), values.end()) {
  if (static_cast<int64_t>(data_.size()) != shape_numel(shape_))
    throw std::invalid_argument("Tensor: " + std::to_string(data_.size()) + " values do not fill shape " +
                                shape_string(shape_));
}

int64_t Tensor::dim(int axis) const {
  const int r = rank();
  const int a = axis < 0 ? axis + r : axis;
  if (a < 0 || a >= r)
    throw std::out_of_range("Tensor::dim: axis " + std::to_string(axis) + " out of range for " + shape_string(shape_));
  return shape_[static_cast<size_t>(a)];
}

namespace {
int64_t flat_index(const Shape& shape, std::initializer_list<int64_t> index) {
  if (index.size() != shape.size())
    throw std::out_of_range("Tensor::at: " + std::to_string(index.size()) + " indices for " + shape_string(shape));
  int64_t flat = 0;
  size_t axis = 0;
  for (int64_t i : index) {
    if (i < 0 || i >= shape[axis])
      throw std::out_of_range("Tensor::at: index " + std::to_string(i) + " out of range on axis " +
                              std::to_string(axis) + " of " + shape_string(shape));
    flat = flat * shape[axis] + i;
    ++axis;
  }
  return flat;
}

Shape resolve_reshape(const Shape& from, Shape to) {
  int64_t known = 1;
  int inferred = -1;
  for (size_t i = 0; i < to.size(); ++i) {
    if (to[i] == -1) {
      if (inferred >= 0) throw std::invalid_argument("reshape: more than one -1 in " + shape_string(to));
      inferred = static_cast<int>(i);
    } else {
      known *= to[i];
    }
  }
  const int64_t n = shape_numel(from);
  if (inferred >= 0 && known > 0 && n % known == 0) to[static_cast<size_t>(inferred)] = n / known;
  if (shape_numel(to) != n)
    throw std::invalid_argument("reshape: cannot view " + shape_string(from) + " as " + shape_string(to));
  return to;
}
}  // namespace

float& Tensor::at(std::initializer_list<int64_t> index) {
  return data_[static_cast<size_t>(flat_index(shape_, index))];
}
float Tensor::at(std::initializer_list<int64_t> index) const {
  return data_[static_cast<size_t>(flat_index(shape_, index))];
}

Tensor Tensor::reshaped(Shape shape) const& {
  Tensor out = *this;
  out.shape_ = resolve_reshape(shape_, std::move(shape));
  return out;
}

Tensor Tensor::reshaped(Shape shape) && {
  shape_ = resolve_reshape(shape_, std::move(shape));
  return std::move(*this);
}

MatrixMap Tensor::matrix() {
  const int64_t cols = rank() == 0 ? 1 : shape_.back();
  const int64_t rows = cols == 0 ? 0 : numel() / cols;
  return MatrixMap(data_.data(), rows, cols);
}

ConstMatrixMap Tensor::matrix() const {
  const int64_t cols = rank() == 0 ? 1 : shape_.back();
  const int64_t rows = cols == 0 ? 0 : numel() / cols;
  return ConstMatrixMap(data_.data(), rows, cols);
}

void Tensor::fill(float value) { std::fill(data_.begin(), data_.end(), value); }

bool Tensor::all_finite() const {
  for (float v : data_)
    if (!std::isfinite(v)) return false;
  return true;
}

void check_shape(const Tensor& tensor, const Shape& expected, std::string_view where, std::string_view name) {
  bool ok = tensor.rank() == static_cast<int>(expected.size());
  for (size_t i = 0; ok && i < expected.size(); ++i) ok = expected[i] == -1 || expected[i] == tensor.shape()[i];
  if (!ok)
    throw std::invalid_argument(std::string(where) + ": expected " + std::string(name) + " of shape " +
                                shape_string(expected) + ", got " + shape_string(tensor.shape()));
}

void check_last_dim(const Tensor& tensor, int64_t last, std::string_view where, std::string_view name) {
  if (tensor.rank() == 0 || tensor.shape().back() != last)
    throw std::invalid_argument(std::string(where) + ": expected " + std::string(name) + " of shape (..., " +
                                std::to_string(last) + "), got " + shape_string(tensor.shape()));
}

}  // namespace up
