#include "core/model/s2d.h"

#include "core/nn/activations.h"

namespace up::model {

S2d::S2d(ParameterStore& store, const std::string& prefix, int64_t d, float threshold, Rng& rng)
    : name_(prefix), threshold_(threshold) {
  theta_ = store.declare(prefix + ".theta", {d});  // zero-initialised
  gate_ = Linear(store, prefix + ".gate", {.in_features = d, .out_features = d}, rng);
}

Tensor S2d::forward(const Tensor& prior, S2dCache* cache, Tensor* mask) const {
  const int64_t d = theta_.info().shape[0];
  check_shape(prior, {-1, d}, name_, "prior");
  Tensor shifted = prior;  // F_a = F + θ
  shifted.matrix().rowwise() += theta_.value_vector().transpose();
  LinearCache gate_cache;
  Tensor probability = activation_forward(Activation::kSigmoid, gate_.forward(shifted, &gate_cache), nullptr);
  Tensor out(prior.shape());
  if (mask) *mask = Tensor(prior.shape());
  for (int64_t i = 0; i < prior.numel(); ++i) {
    const float m = probability[i] > threshold_ ? 1.0f : 0.0f;
    // m_st = m + p − stop_grad(p): numerically m, as PyTorch computes it
    out[i] = prior[i] * ((m + probability[i]) - probability[i]);
    if (mask) (*mask)[i] = m;
  }
  if (cache) *cache = S2dCache{prior, std::move(probability), std::move(gate_cache)};
  return out;
}

void S2d::backward(const Tensor& dout, const S2dCache& cache) const {
  check_shape(dout, cache.prior.shape(), name_, "dout");
  // ∂out/∂p = F (straight-through), ∂p/∂z = p (1 − p)
  Tensor dz(dout.shape());
  for (int64_t i = 0; i < dz.numel(); ++i) {
    const float p = cache.probability[i];
    dz[i] = dout[i] * cache.prior[i] * p * (1.0f - p);
  }
  const bool theta_trainable = theta_.requires_grad();
  Tensor dshifted = gate_.backward(dz, cache.gate, theta_trainable);
  if (theta_trainable) {
    theta_.grad_vector() += dshifted.matrix().colwise().sum().transpose();
    theta_.gradient_ready();
  }
}

float masked_share(const Tensor& mask) {
  if (mask.numel() == 0) return 0.0f;
  double kept = 0.0;
  for (int64_t i = 0; i < mask.numel(); ++i) kept += mask[i];
  return static_cast<float>(1.0 - kept / static_cast<double>(mask.numel()));
}

}  // namespace up::model
