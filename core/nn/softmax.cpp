#include "core/nn/softmax.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace up {

namespace {

void check_same_shape(const Tensor& dy, const Tensor& y, const char* where) {
  if (dy.shape() != y.shape())
    throw std::invalid_argument(std::string(where) + ": dy " + shape_string(dy.shape()) +
                                " does not match the forward shape " + shape_string(y.shape()));
}

// y = kernel(x) row by row; the cache keeps y.
Tensor rowwise_forward(const Tensor& x, void (*kernel)(Eigen::Ref<RowMatrix>), SoftmaxCache* cache) {
  Tensor y = x;
  kernel(y.matrix());
  if (cache) cache->output = y;
  return y;
}

}  // namespace

void softmax_rows_inplace(Eigen::Ref<RowMatrix> rows) {
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    auto row = rows.row(r);
    const float max = row.maxCoeff();
    row = (row.array() - max).exp();
    row /= row.sum();
  }
}

void log_softmax_rows_inplace(Eigen::Ref<RowMatrix> rows) {
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    auto row = rows.row(r);
    const float max = row.maxCoeff();
    const float log_sum = std::log((row.array() - max).exp().sum()) + max;
    row.array() -= log_sum;
  }
}

Tensor softmax_forward(const Tensor& x, SoftmaxCache* cache) { return rowwise_forward(x, softmax_rows_inplace, cache); }

Tensor softmax_backward(const Tensor& dy, const SoftmaxCache& cache) {
  check_same_shape(dy, cache.output, "softmax");
  const ConstMatrixMap y = cache.output.matrix();
  const ConstMatrixMap g = dy.matrix();
  Tensor dx(dy.shape());
  // dx = y ⊙ (dy − rowsum(dy ⊙ y))
  const Eigen::VectorXf dot = (g.array() * y.array()).rowwise().sum();
  dx.matrix().array() = y.array() * (g.array().colwise() - dot.array());
  return dx;
}

Tensor log_softmax_forward(const Tensor& x, SoftmaxCache* cache) {
  return rowwise_forward(x, log_softmax_rows_inplace, cache);
}

Tensor log_softmax_backward(const Tensor& dy, const SoftmaxCache& cache) {
  check_same_shape(dy, cache.output, "log_softmax");
  const ConstMatrixMap log_p = cache.output.matrix();
  const ConstMatrixMap g = dy.matrix();
  Tensor dx(dy.shape());
  // dx = dy − exp(y) rowsum(dy)
  const Eigen::VectorXf total = g.rowwise().sum();
  dx.matrix().array() = g.array() - log_p.array().exp().colwise() * total.array();
  return dx;
}

}  // namespace up
