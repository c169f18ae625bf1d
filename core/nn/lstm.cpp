#include "core/nn/lstm.h"

#include <cmath>
#include <utility>

namespace up {

namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

// One step's gate math for B rows, fused:
//   gates (B, 4H) pre-activations in, activations out; c_prev (B, H) or null for t = 0;
//   c, c_tanh, h (B, H) out.
void lstm_cell_forward(int64_t batch, int64_t H, float* gates, const float* c_prev, float* c, float* c_tanh, float* h) {
  for (int64_t b = 0; b < batch; ++b) {
    float* a = gates + b * 4 * H;
    ArrayMap input_forget(a, 2 * H), cand(a + 2 * H, H), out(a + 3 * H, H);
    input_forget = input_forget.logistic();
    cand = cand.tanh();
    out = out.logistic();
    ArrayMap i(a, H), f(a + H, H), cb(c + b * H, H), tb(c_tanh + b * H, H), hb(h + b * H, H);
    if (c_prev) cb = f * ConstArrayMap(c_prev + b * H, H) + i * cand;
    else cb = i * cand;
    tb = cb.tanh();
    hb = out * tb;
  }
}

// The same step backwards. dh = output_grad + hidden_carry; writes the pre-activation gradients
// gate_grads (B, 4H) and replaces cell_carry (B, H) by dL/dc_{t-1}.
//   do = dh ⊙ tanh(c)        dc = dh ⊙ o ⊙ (1 − tanh²c) + cell_carry
//   di = dc ⊙ g  df = dc ⊙ c_{t-1}  dg = dc ⊙ i  dc_{t-1} = dc ⊙ f
//   da = (di ⊙ i(1−i), df ⊙ f(1−f), dg ⊙ (1−g²), do ⊙ o(1−o))
void lstm_cell_backward(int64_t batch, int64_t H, const float* gates, const float* c_prev, const float* c_tanh,
                        const float* output_grad, const float* hidden_carry, float* cell_carry, float* gate_grads) {
  for (int64_t b = 0; b < batch; ++b) {
    const float* a = gates + b * 4 * H;
    ConstArrayMap i(a, H), f(a + H, H), g(a + 2 * H, H), o(a + 3 * H, H);
    ConstArrayMap tc(c_tanh + b * H, H);
    ConstArrayMap dy(output_grad + b * H, H), dh_carry(hidden_carry + b * H, H);  // dh = dy + dh_carry
    ArrayMap dc(cell_carry + b * H, H);  // holds the carry in, dc, then dc ⊙ f: no temporaries
    float* d = gate_grads + b * 4 * H;
    ArrayMap(d + 3 * H, H) = (dy + dh_carry) * tc * o * (1.0f - o);
    dc += (dy + dh_carry) * o * (1.0f - tc.square());
    ArrayMap(d, H) = dc * g * i * (1.0f - i);
    if (c_prev) ArrayMap(d + H, H) = dc * ConstArrayMap(c_prev + b * H, H) * f * (1.0f - f);
    else ArrayMap(d + H, H).setZero();
    ArrayMap(d + 2 * H, H) = dc * i * (1.0f - g.square());
    dc *= f;
  }
}

}  // namespace

Lstm::Lstm(ParameterStore& store, const std::string& prefix, LstmConfig config, Rng& rng)
    : RecurrentLayer(store, prefix, config, 4, rng) {}

void Lstm::forward_layer(const RecurrentLayerParams& p, const Tensor& input, LstmLayerCache& layer, LstmCache&) const {
  const int64_t T = input.dim(0), B = input.dim(1), H = config_.hidden_size;
  reuse_or_allocate(layer.gates, {T, B, 4 * H});
  reuse_or_allocate(layer.cell, {T, B, H});
  reuse_or_allocate(layer.cell_tanh, {T, B, H});
  reuse_or_allocate(layer.hidden, {T, B, H});
  const Eigen::RowVectorXf bias = (p.bias_ih.value_vector() + p.bias_hh.value_vector()).transpose();  // (4H)
  const auto w_ih = p.weight_ih.value_matrix();
  const auto w_hh = p.weight_hh.value_matrix();
  for (int64_t t = 0; t < T; ++t) {
    // a_t = (b_ih + b_hh) + x_t W_ih^T + h_{t-1} W_hh^T, all on step t's (B, 4H) block, which so
    // stays in cache into the gate pass (one pass over the whole (T, B, 4H) buffer for the input
    // projection first would write it out to memory and read it back).
    auto gates_t = row_block(layer.gates, t * B, B);
    gates_t.rowwise() = bias;
    gates_t.noalias() += row_block(input, t * B, B) * w_ih.transpose();
    if (t > 0) gates_t.noalias() += row_block(layer.hidden, (t - 1) * B, B) * w_hh.transpose();
    lstm_cell_forward(B, H, layer.gates.data() + t * B * 4 * H, t > 0 ? layer.cell.data() + (t - 1) * B * H : nullptr,
                      layer.cell.data() + t * B * H, layer.cell_tanh.data() + t * B * H,
                      layer.hidden.data() + t * B * H);
  }
}

void Lstm::backward_layer(const RecurrentLayerParams& p, const Tensor& input, const LstmLayerCache& layer,
                          const Tensor& output_grad, LstmCache& s, Tensor* input_grad) const {
  const int64_t T = layer.hidden.dim(0), B = layer.hidden.dim(1), H = config_.hidden_size;
  reuse_or_allocate(s.gate_grads, {T, B, 4 * H});
  reuse_or_allocate(s.hidden_carry, {B, H});
  reuse_or_allocate(s.cell_carry, {B, H});
  s.hidden_carry.fill(0.0f);
  s.cell_carry.fill(0.0f);
  const auto w_hh = p.weight_hh.value_matrix();
  const bool bias_grad = p.bias_ih.requires_grad() || p.bias_hh.requires_grad();
  Eigen::VectorXf gate_grad_sum = Eigen::VectorXf::Zero(4 * H);  // (4H) Σ_t Σ_b da_t
  for (int64_t t = T - 1; t >= 0; --t) {
    lstm_cell_backward(B, H, layer.gates.data() + t * B * 4 * H, t > 0 ? layer.cell.data() + (t - 1) * B * H : nullptr,
                       layer.cell_tanh.data() + t * B * H, output_grad.data() + t * B * H, s.hidden_carry.data(),
                       s.cell_carry.data(), s.gate_grads.data() + t * B * 4 * H);
    const auto da_t = row_block(s.gate_grads, t * B, B);  // (B, 4H)
    // While da_t is in cache: the bias sum and dW_ih += da_t^T x_t (I columns only), which would
    // otherwise each read the whole (T, B, 4H) buffer back from memory after the loop.
    if (bias_grad) gate_grad_sum += da_t.colwise().sum().transpose();
    if (p.weight_ih.requires_grad())
      p.weight_ih.grad_matrix().noalias() += da_t.transpose() * row_block(input, t * B, B);
    // dL/dh_{t-1} = da_t W_hh (not needed for h_{-1}, which is the constant zero state)
    if (t > 0) s.hidden_carry.matrix().noalias() = da_t * w_hh;
  }
  // dW_hh of all steps at once: dW_hh += Σ_{t≥1} da_t^T h_{t-1}.
  if (p.weight_hh.requires_grad()) {
    if (T > 1)
      p.weight_hh.grad_matrix().noalias() +=
          row_block(s.gate_grads, B, (T - 1) * B).transpose() * row_block(layer.hidden, 0, (T - 1) * B);
    p.weight_hh.gradient_ready();
  }
  if (p.weight_ih.requires_grad()) p.weight_ih.gradient_ready();
  if (bias_grad) {
    for (const ParamRef& bias : {p.bias_ih, p.bias_hh}) {
      if (!bias.requires_grad()) continue;
      bias.grad_vector() += gate_grad_sum;
      bias.gradient_ready();
    }
  }
  if (!input_grad) return;
  reuse_or_allocate(*input_grad, input.shape());
  input_grad->matrix().noalias() = s.gate_grads.matrix() * p.weight_ih.value_matrix();
}

}  // namespace up
