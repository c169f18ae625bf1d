// A small regression model of core/nn/linear.h layers for the data-parallel tests:
//   x (N, 6) -> Linear(6, 9) -> tanh -> Linear(9, 7) -> tanh -> Linear(7, 3) -> y (N, 3)
//   loss = mean over rows of 0.5 * ||y - target||^2
// and its batches: batch_for(step, rows) is the same global batch on every rank, so a rank can
// take its rows and a single-process reference can take all of them.
#pragma once

#include "core/nn/linear.h"
#include "core/tensor/parameter_store.h"
#include "core/tensor/random.h"
#include "core/tensor/tensor.h"

#include <cmath>
#include <cstdint>

namespace up::testing {

struct Batch {
  Tensor x;       // (N, 6)
  Tensor target;  // (N, 3)
};

inline Batch batch_for(int64_t step, int64_t rows) {
  Rng rng(1000 + static_cast<uint64_t>(step));
  Batch batch{Tensor({rows, 6}), Tensor({rows, 3})};
  for (int64_t i = 0; i < batch.x.numel(); ++i) batch.x[i] = rng.uniform(-1.0f, 1.0f);
  for (int64_t i = 0; i < batch.target.numel(); ++i) batch.target[i] = rng.uniform(-0.5f, 0.5f);
  return batch;
}

// Rows [begin, begin + count) of a batch.
inline Batch rows_of(const Batch& batch, int64_t begin, int64_t count) {
  Batch part{Tensor({count, 6}), Tensor({count, 3})};
  for (int64_t i = 0; i < count * 6; ++i) part.x[i] = batch.x[begin * 6 + i];
  for (int64_t i = 0; i < count * 3; ++i) part.target[i] = batch.target[begin * 3 + i];
  return part;
}

class SmallModel {
 public:
  SmallModel(ParameterStore& store, uint64_t seed) {
    Rng rng(seed);
    first_ = Linear(store, "net.first", {6, 9, true}, rng);
    second_ = Linear(store, "net.second", {9, 7, true}, rng);
    head_ = Linear(store, "net.head", {7, 3, true}, rng);
  }

  // Forward and backward of the mean loss over the batch's rows; returns the loss.
  float forward_backward(const Batch& batch) {
    LinearCache c1, c2, c3;
    Tensor h1 = tanh(first_.forward(batch.x, &c1));
    Tensor h2 = tanh(second_.forward(h1, &c2));
    Tensor y = head_.forward(h2, &c3);
    const int64_t rows = batch.x.dim(0);
    Tensor dy(y.shape());
    double loss = 0.0;
    for (int64_t i = 0; i < y.numel(); ++i) {
      const float diff = y[i] - batch.target[i];
      loss += 0.5 * diff * diff;
      dy[i] = diff / static_cast<float>(rows);  // d(mean loss)/dy
    }
    Tensor dh2 = tanh_backward(head_.backward(dy, c3, true), h2);
    Tensor dh1 = tanh_backward(second_.backward(dh2, c2, true), h1);
    first_.backward(dh1, c1, false);
    return static_cast<float>(loss / static_cast<double>(rows));
  }

 private:
  static Tensor tanh(Tensor t) {
    for (int64_t i = 0; i < t.numel(); ++i) t[i] = std::tanh(t[i]);
    return t;
  }
  static Tensor tanh_backward(Tensor d, const Tensor& out) {  // d * (1 - tanh^2)
    for (int64_t i = 0; i < d.numel(); ++i) d[i] *= 1.0f - out[i] * out[i];
    return d;
  }

  Linear first_, second_, head_;
};

inline void sgd_step(ParameterStore& store, float lr) {
  auto values = store.values();
  auto grads = store.grads();
  for (size_t i = 0; i < values.size(); ++i) values[i] -= lr * grads[i];
}

}  // namespace up::testing
