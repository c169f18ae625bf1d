// Gradient-norm clipping, as torch.nn.utils.clip_grad_norm_(parameters, max_norm) (L2 norm):
//   total = sqrt(Σ g²) over every trainable parameter's gradient
//   if max_norm / (total + 1e-6) < 1: every trainable gradient is scaled by that factor.
// Returns total (before clipping). A non-finite total throws naming the first parameter with a
// non-finite gradient, and leaves the gradients untouched.
#pragma once

#include "core/tensor/parameter_store.h"

namespace up {

double clip_grad_norm(ParameterStore& store, double max_norm);

}  // namespace up
