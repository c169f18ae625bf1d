// A dense float32 tensor: an owning, contiguous, row-major (C order) buffer with an explicit shape.
//
// This is deliberately small: it is storage plus shape checks plus Eigen views. Layers do their
// arithmetic through the Eigen views (matrix() treats the last axis as columns and everything
// before it as rows), so a (B, T, D) activation is a (B*T, D) matrix to a Linear layer.
// It is not a view type and has no broadcasting or autograd: backward passes are explicit.
//
// Storage is aligned to EIGEN_MAX_ALIGN_BYTES (64 with AVX-512): Eigen peels unaligned heads of
// reductions by address, so with malloc's 16-byte alignment the same inputs could round
// differently from run to run. Aligned buffers make every run bit-reproducible (exact resume).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace up {

using Shape = std::vector<int64_t>;
using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixMap = Eigen::Map<RowMatrix>;
using ConstMatrixMap = Eigen::Map<const RowMatrix>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

// Eigen's aligned allocator, except that constructing an element with no value leaves it
// uninitialised (default- instead of value-initialisation), so a tensor's storage can be sized
// without a zero-filling pass (Tensor::uninitialized). Every other construction is unchanged.
template <typename T>
struct UninitialisingAlignedAllocator : Eigen::aligned_allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitialisingAlignedAllocator<U>;
  };
  UninitialisingAlignedAllocator() = default;
  template <typename U>
  UninitialisingAlignedAllocator(const UninitialisingAlignedAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* where) noexcept {
    ::new (static_cast<void*>(where)) U;
  }
  template <typename U, typename... Args>
  void construct(U* where, Args&&... args) {
    ::new (static_cast<void*>(where)) U(std::forward<Args>(args)...);
  }
};
using TensorStorage = std::vector<float, UninitialisingAlignedAllocator<float>>;

std::string shape_string(const Shape& shape);  // "(2, 3, 4)"
int64_t shape_numel(const Shape& shape);       // product of the extents; 1 for a scalar

class Tensor {
 public:
  Tensor() = default;
  explicit Tensor(Shape shape, float fill = 0.0f);  // every element = fill
  Tensor(Shape shape, std::vector<float> values);   // values.size() must equal the shape's numel

  static Tensor zeros_like(const Tensor& other) { return Tensor(other.shape_); }
  // A tensor whose elements are NOT initialised (arbitrary values): only for outputs of which
  // the caller writes every element before anything reads one (saves the zero-filling pass).
  static Tensor uninitialized(Shape shape);

  const Shape& shape() const { return shape_; }
  int rank() const { return static_cast<int>(shape_.size()); }
  int64_t dim(int axis) const;  // negative axes count from the end, as in PyTorch
  int64_t numel() const { return static_cast<int64_t>(data_.size()); }
  bool empty() const { return data_.empty(); }

  float* data() { return data_.data(); }
  const float* data() const { return data_.data(); }
  float& operator[](int64_t i) { return data_[static_cast<size_t>(i)]; }
  float operator[](int64_t i) const { return data_[static_cast<size_t>(i)]; }
  // A copy (for tests and I/O): never take begin() and end() of two calls; use data() and numel().
  std::vector<float> values() const { return {data_.begin(), data_.end()}; }

  // Element access by full index, e.g. t.at({b, t, d}); bounds are checked.
  float& at(std::initializer_list<int64_t> index);
  float at(std::initializer_list<int64_t> index) const;

  // Same data, new shape with the same numel; one extent may be -1 (inferred).
  Tensor reshaped(Shape shape) const&;
  Tensor reshaped(Shape shape) &&;

  // (numel / last, last) row-major view; a rank-0/1 tensor is one row.
  MatrixMap matrix();
  ConstMatrixMap matrix() const;
  VectorMap vector() { return VectorMap(data_.data(), numel()); }
  ConstVectorMap vector() const { return ConstVectorMap(data_.data(), numel()); }

  void fill(float value);
  bool all_finite() const;

 private:
  Shape shape_;
  TensorStorage data_;
};

// Throws std::invalid_argument "<where>: expected <name> of shape (..), got (..)" on mismatch.
// An expected extent of -1 matches any size.
void check_shape(const Tensor& tensor, const Shape& expected, std::string_view where, std::string_view name = "input");
// Throws the same message when the last extent is not `last` (any leading axes allowed).
void check_last_dim(const Tensor& tensor, int64_t last, std::string_view where, std::string_view name = "input");

}  // namespace up
