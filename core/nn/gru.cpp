#include "core/nn/gru.h"

#include <utility>

namespace up {

namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

// One step's gate math for B rows, fused:
//   gates (B, 3H) in: x W_ih^T + b_ih; out: activated r, z, n
//   hidden_proj (B, 3H) h_{t-1} W_hh^T + b_hh;  h_prev (B, H) or null at t = 0
//   hidden_n (B, H) out: the h-part of n's pre-activation;  h (B, H) out
void gru_cell_forward(int64_t batch, int64_t H, float* gates, const float* hidden_proj, const float* h_prev,
                      float* hidden_n, float* h) {
  for (int64_t b = 0; b < batch; ++b) {
    float* a = gates + b * 3 * H;
    const float* p = hidden_proj + b * 3 * H;
    ArrayMap reset_update(a, 2 * H), n(a + 2 * H, H), z(a + H, H), r(a, H);
    reset_update = (reset_update + ConstArrayMap(p, 2 * H)).logistic();
    ArrayMap hn(hidden_n + b * H, H);
    hn = ConstArrayMap(p + 2 * H, H);
    n = (n + r * hn).tanh();
    ArrayMap hb(h + b * H, H);
    if (h_prev) hb = (1.0f - z) * n + z * ConstArrayMap(h_prev + b * H, H);
    else hb = (1.0f - z) * n;
  }
}

// The same step backwards. dh = output_grad + hidden_carry;
//   dz = dh ⊙ (h_{t-1} − n)   dn = dh ⊙ (1 − z)   da_n = dn ⊙ (1 − n²)   dr = da_n ⊙ hidden_n
//   input_gate_grads  (B, 3H) = (dr ⊙ r(1−r), dz ⊙ z(1−z), da_n)
//   hidden_gate_grads (B, 3H) = (dr ⊙ r(1−r), dz ⊙ z(1−z), da_n ⊙ r)
// and hidden_carry (B, H) becomes the direct part dh ⊙ z of dL/dh_{t-1} (the caller adds the
// recurrent part hidden_gate_grads W_hh).
void gru_cell_backward(int64_t batch, int64_t H, const float* gates, const float* hidden_n, const float* h_prev,
                       const float* output_grad, float* hidden_carry, float* input_gate_grads,
                       float* hidden_gate_grads) {
  for (int64_t b = 0; b < batch; ++b) {
    const float* a = gates + b * 3 * H;
    ConstArrayMap r(a, H), z(a + H, H), n(a + 2 * H, H);
    ConstArrayMap dy(output_grad + b * H, H);
    ArrayMap carry(hidden_carry + b * H, H);  // dh = dy + carry; replaced by dh ⊙ z at the end
    float* dx = input_gate_grads + b * 3 * H;
    float* dhh = hidden_gate_grads + b * 3 * H;
    ArrayMap da_n(dx + 2 * H, H);
    da_n = (dy + carry) * (1.0f - z) * (1.0f - n.square());
    ArrayMap(dx, H) = da_n * ConstArrayMap(hidden_n + b * H, H) * r * (1.0f - r);
    if (h_prev) ArrayMap(dx + H, H) = (dy + carry) * (ConstArrayMap(h_prev + b * H, H) - n) * z * (1.0f - z);
    else ArrayMap(dx + H, H) = -(dy + carry) * n * z * (1.0f - z);
    ArrayMap(dhh, 2 * H) = ConstArrayMap(dx, 2 * H);
    ArrayMap(dhh + 2 * H, H) = da_n * r;
    carry = (dy + carry) * z;
  }
}

}  // namespace

Gru::Gru(ParameterStore& store, const std::string& prefix, GruConfig config, Rng& rng)
    : RecurrentLayer(store, prefix, config, 3, rng) {}

void Gru::forward_layer(const RecurrentLayerParams& p, const Tensor& input, GruLayerCache& layer, GruCache& s) const {
  const int64_t T = input.dim(0), B = input.dim(1), H = config_.hidden_size;
  reuse_or_allocate(layer.gates, {T, B, 3 * H});
  reuse_or_allocate(layer.hidden_n, {T, B, H});
  reuse_or_allocate(layer.hidden, {T, B, H});
  reuse_or_allocate(s.step_hidden_proj, {B, 3 * H});
  const auto w_ih = p.weight_ih.value_matrix();
  const auto w_hh = p.weight_hh.value_matrix();
  for (int64_t t = 0; t < T; ++t) {
    // The input projection x_t W_ih^T + b_ih per step, so step t's (B, 3H) block stays in cache
    // into the gate pass (as in core/nn/lstm.cpp).
    auto gates_t = row_block(layer.gates, t * B, B);
    gates_t.noalias() = row_block(input, t * B, B) * w_ih.transpose();
    gates_t.rowwise() += p.bias_ih.value_vector().transpose();
    auto proj = s.step_hidden_proj.matrix();
    if (t > 0) proj.noalias() = row_block(layer.hidden, (t - 1) * B, B) * w_hh.transpose();
    else proj.setZero();
    proj.rowwise() += p.bias_hh.value_vector().transpose();
    gru_cell_forward(B, H, layer.gates.data() + t * B * 3 * H, s.step_hidden_proj.data(),
                     t > 0 ? layer.hidden.data() + (t - 1) * B * H : nullptr, layer.hidden_n.data() + t * B * H,
                     layer.hidden.data() + t * B * H);
  }
}

void Gru::backward_layer(const RecurrentLayerParams& p, const Tensor& input, const GruLayerCache& layer,
                         const Tensor& output_grad, GruCache& s, Tensor* input_grad) const {
  const int64_t T = layer.hidden.dim(0), B = layer.hidden.dim(1), H = config_.hidden_size;
  reuse_or_allocate(s.input_gate_grads, {T, B, 3 * H});
  reuse_or_allocate(s.hidden_gate_grads, {T, B, 3 * H});
  reuse_or_allocate(s.hidden_carry, {B, H});
  s.hidden_carry.fill(0.0f);
  const auto w_hh = p.weight_hh.value_matrix();
  Eigen::VectorXf input_gate_grad_sum = Eigen::VectorXf::Zero(3 * H);   // (3H) Σ_t Σ_b dgx_t
  Eigen::VectorXf hidden_gate_grad_sum = Eigen::VectorXf::Zero(3 * H);  // (3H) Σ_t Σ_b dgh_t
  for (int64_t t = T - 1; t >= 0; --t) {
    gru_cell_backward(B, H, layer.gates.data() + t * B * 3 * H, layer.hidden_n.data() + t * B * H,
                      t > 0 ? layer.hidden.data() + (t - 1) * B * H : nullptr, output_grad.data() + t * B * H,
                      s.hidden_carry.data(), s.input_gate_grads.data() + t * B * 3 * H,
                      s.hidden_gate_grads.data() + t * B * 3 * H);
    const auto dgx_t = row_block(s.input_gate_grads, t * B, B);   // (B, 3H)
    const auto dgh_t = row_block(s.hidden_gate_grads, t * B, B);  // (B, 3H)
    // While step t's gate gradients are in cache: the bias sums and dW_ih += dgx_t^T x_t (I
    // columns only), which would otherwise each read a whole (T, B, 3H) buffer back after the loop.
    if (p.bias_ih.requires_grad()) input_gate_grad_sum += dgx_t.colwise().sum().transpose();
    if (p.bias_hh.requires_grad()) hidden_gate_grad_sum += dgh_t.colwise().sum().transpose();
    if (p.weight_ih.requires_grad())
      p.weight_ih.grad_matrix().noalias() += dgx_t.transpose() * row_block(input, t * B, B);
    // dL/dh_{t-1} = dh ⊙ z + dgh_t W_hh (h_{-1} is the constant zero state: not needed)
    if (t > 0) s.hidden_carry.matrix().noalias() += dgh_t * w_hh;
  }
  // dW_hh of all steps at once: dW_hh += Σ_{t≥1} dgh_t^T h_{t-1}
  if (p.weight_hh.requires_grad()) {
    if (T > 1)
      p.weight_hh.grad_matrix().noalias() +=
          row_block(s.hidden_gate_grads, B, (T - 1) * B).transpose() * row_block(layer.hidden, 0, (T - 1) * B);
    p.weight_hh.gradient_ready();
  }
  if (p.weight_ih.requires_grad()) p.weight_ih.gradient_ready();
  if (p.bias_ih.requires_grad()) {
    p.bias_ih.grad_vector() += input_gate_grad_sum;
    p.bias_ih.gradient_ready();
  }
  if (p.bias_hh.requires_grad()) {
    p.bias_hh.grad_vector() += hidden_gate_grad_sum;
    p.bias_hh.gradient_ready();
  }
  if (!input_grad) return;
  reuse_or_allocate(*input_grad, input.shape());
  input_grad->matrix().noalias() = s.input_gate_grads.matrix() * p.weight_ih.value_matrix();
}

}  // namespace up
