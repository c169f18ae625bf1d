// Huber / SmoothL1 loss with δ = 1 and mean reduction, as torch.nn.SmoothL1Loss() (beta = 1):
//   l(d) = 0.5 d²        if |d| < 1
//        = |d| − 0.5     otherwise,        d = prediction − target,  loss = mean over elements
//   dl/dd = d if |d| < 1, else sign(d)
#pragma once

#include "core/tensor/tensor.h"

#include <string_view>

namespace up {

struct SmoothL1Cache {
  Tensor difference;  // (same shape as prediction) prediction − target
};

// prediction and target of the same shape; returns the mean loss. cache may be null.
float smooth_l1_forward(const Tensor& prediction, const Tensor& target, SmoothL1Cache* cache,
                        std::string_view where = "smooth_l1");
// dL/dprediction for an upstream gradient dloss of the mean loss (same shape as prediction).
Tensor smooth_l1_backward(float dloss, const SmoothL1Cache& cache);

}  // namespace up
