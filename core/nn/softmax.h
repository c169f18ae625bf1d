// Softmax and log-softmax over the LAST axis, as torch.softmax(x, -1) / torch.log_softmax(x, -1).
//
//   x (N..., C) -> y (N..., C)
//
// Both subtract the row maximum first, so large logits never overflow. A row of -inf logits
// (everything masked) is not handled here: attention handles fully masked rows itself.
// Forward saves the output; backward differentiates
//   softmax:     y = e^x / Σe^x      dx = y ⊙ (dy − Σ_c dy_c y_c)
//   log-softmax: y = x − log Σe^x    dx = dy − softmax(x) Σ_c dy_c
#pragma once

#include "core/tensor/tensor.h"

namespace up {

struct SoftmaxCache {
  Tensor output;  // (N..., C) y (for log-softmax: log-probabilities)
};

Tensor softmax_forward(const Tensor& x, SoftmaxCache* cache);
Tensor softmax_backward(const Tensor& dy, const SoftmaxCache& cache);

Tensor log_softmax_forward(const Tensor& x, SoftmaxCache* cache);
Tensor log_softmax_backward(const Tensor& dy, const SoftmaxCache& cache);

// In place over the rows of a (rows, C) matrix: the kernels the layers above and attention share.
void softmax_rows_inplace(Eigen::Ref<RowMatrix> rows);
void log_softmax_rows_inplace(Eigen::Ref<RowMatrix> rows);

}  // namespace up
