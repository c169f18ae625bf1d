// Structural tensor operations and their backwards: concat, slice, gather along an axis.
//
// Every op views a tensor around `axis` (negative counts from the end) as
//   (outer, A, inner)  with outer = product of the extents before axis, inner = after it,
// and moves whole contiguous `inner` runs with memcpy, so they cost one pass over memory.
//
//   concat  parts[k] (..., A_k, ...) -> y (..., Σ A_k, ...)             torch.cat(parts, axis)
//   slice   x (..., A, ...) -> y (..., end − start, ...)               x.narrow(axis, start, len)
//   gather  x (outer..., A, inner...), indices (outer..., K) in [0, A)
//           -> y (outer..., K, inner...), y[o, k, :] = x[o, indices[o, k], :]
//           (torch.gather(x, axis, indices expanded over the inner axes)); e.g. the best mode of
//           every (batch, agent): x (B, N, M, T, 4), axis 2, indices (B, N, 1) -> (B, N, 1, T, 4).
// Backwards route dy back: concat splits it, slice and gather scatter(-add) into zeros.
#pragma once

#include "core/tensor/tensor.h"

#include <cstdint>
#include <vector>

namespace up {

Tensor concat(const std::vector<const Tensor*>& parts, int axis);
// dy (..., Σ A_k, ...) -> one gradient per part, with the parts' extents along axis.
std::vector<Tensor> concat_backward(const Tensor& dy, const std::vector<int64_t>& extents, int axis);

Tensor slice(const Tensor& x, int axis, int64_t start, int64_t end);
// dy (..., end − start, ...) -> dx (input_shape), zero outside [start, end).
Tensor slice_backward(const Tensor& dy, const Shape& input_shape, int axis, int64_t start);

// indices has outer · K entries, K = indices.size() / outer.
Tensor gather(const Tensor& x, int axis, const std::vector<int64_t>& indices);
// dy (outer..., K, inner...) -> dx (input_shape), dx[o, indices[o, k], :] += dy[o, k, :].
Tensor gather_backward(const Tensor& dy, const Shape& input_shape, int axis, const std::vector<int64_t>& indices);

// The (outer, A, inner) view of a shape around an axis; throws naming the axis and shape.
struct AxisView {
  int axis = 0;  // normalised to [0, rank)
  int64_t outer = 1;
  int64_t extent = 1;
  int64_t inner = 1;
};
AxisView axis_view(const Shape& shape, int axis, const char* where);

}  // namespace up
