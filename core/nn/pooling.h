// Max and mean pooling over one axis, optionally masked (true = ignore, as key_padding_mask).
//
//   x    (outer..., A, inner...)   viewed as (outer, A, inner) around `axis`
//   mask (outer..., A) or empty     one flag per pooled position, shared by the inner elements
//   y    (outer..., inner...)       the axis is removed (torch keepdim=False)
//
//   max:  y = max over unmasked a of x[o, a, i]          (torch.max(x.masked_fill(m, -inf), axis))
//   mean: y = Σ unmasked x[o, a, i] / #unmasked           (masked mean)
// A fully masked row is defined as y = 0 with a zero gradient (torch would give -inf / NaN).
// Max routes the gradient to the first maximum (ties are measure-zero for real data).
#pragma once

#include "core/tensor/mask.h"
#include "core/tensor/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

struct MaxPoolCache {
  Shape input_shape;
  int axis = 0;
  std::vector<int64_t> argmax;  // (outer · inner) the chosen a, or -1 for a fully masked row
};

Tensor max_pool_forward(const Tensor& x, int axis, const Mask& mask, MaxPoolCache* cache);
// dy (outer..., inner...) -> dx (outer..., A, inner...)
Tensor max_pool_backward(const Tensor& dy, const MaxPoolCache& cache);

struct MeanPoolCache {
  Shape input_shape;
  int axis = 0;
  Mask mask;                     // (outer..., A) as given, possibly empty
  std::vector<float> inv_count;  // (outer) 1 / #unmasked, 0 for a fully masked row
};

Tensor mean_pool_forward(const Tensor& x, int axis, const Mask& mask, MeanPoolCache* cache);
Tensor mean_pool_backward(const Tensor& dy, const MeanPoolCache& cache);

}  // namespace up
