#include "core/nn/smooth_l1_loss.h"

#include <cmath>
#include <stdexcept>

namespace up {

float smooth_l1_forward(const Tensor& prediction, const Tensor& target, SmoothL1Cache* cache, std::string_view where) {
  check_shape(target, prediction.shape(), where, "target");
  if (prediction.numel() == 0) throw std::invalid_argument(std::string(where) + ": empty prediction");
  double sum = 0.0;
  for (int64_t k = 0; k < prediction.numel(); ++k) {
    const float d = prediction[k] - target[k];
    const float a = std::abs(d);
    sum += a < 1.0f ? 0.5f * d * d : a - 0.5f;
  }
  if (cache) {
    cache->difference = Tensor(prediction.shape());
    cache->difference.vector() = prediction.vector() - target.vector();
  }
  return static_cast<float>(sum / static_cast<double>(prediction.numel()));
}

Tensor smooth_l1_backward(float dloss, const SmoothL1Cache& cache) {
  const Tensor& d = cache.difference;
  Tensor grad(d.shape());
  const float scale = dloss / static_cast<float>(d.numel());
  grad.vector() = d.vector().array().max(-1.0f).min(1.0f) * scale;
  return grad;
}

}  // namespace up
