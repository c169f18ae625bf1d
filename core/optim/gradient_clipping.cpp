#include "core/optim/gradient_clipping.h"

#include "core/optim/trainable_ranges.h"

#include <cmath>
#include <stdexcept>

namespace up {

namespace {
std::string first_non_finite_gradient(const ParameterStore& store) {
  for (const ParameterInfo& info : store.infos())
    for (int64_t k = info.offset; k < info.offset + info.numel; ++k)
      if (!std::isfinite(store.grads()[static_cast<size_t>(k)])) return info.name;
  return "?";
}
}  // namespace

double clip_grad_norm(ParameterStore& store, double max_norm) {
  const std::vector<ElementRange> ranges = trainable_ranges(store);
  float* grad = store.grads().data();
  double sum_of_squares = 0.0;
  for (const ElementRange& r : ranges)
    for (int64_t k = r.begin; k < r.end; ++k) sum_of_squares += static_cast<double>(grad[k]) * grad[k];
  const double total = std::sqrt(sum_of_squares);
  if (!std::isfinite(total))
    throw std::runtime_error("clip_grad_norm: the gradient norm is not finite (first non-finite gradient: '" +
                             first_non_finite_gradient(store) + "')");
  const double coefficient = max_norm / (total + 1e-6);
  if (coefficient < 1.0) {
    const float scale = static_cast<float>(coefficient);
    for (const ElementRange& r : ranges)
      for (int64_t k = r.begin; k < r.end; ++k) grad[k] *= scale;
  }
  return total;
}

}  // namespace up
