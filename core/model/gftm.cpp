#include "core/model/gftm.h"

#include "core/nn/recurrent_parameters.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace up {

// ---------------------------------------------------------------------------------------------
// Max over time
// ---------------------------------------------------------------------------------------------
Tensor max_over_steps_forward(const Tensor& x, StepMaxCache* cache) {
  check_shape(x, {-1, -1, -1}, "max_over_steps", "x");
  const int64_t T = x.dim(0), BD = x.dim(1) * x.dim(2);
  if (T == 0) throw std::invalid_argument("max_over_steps: no steps in " + shape_string(x.shape()));
  Tensor y({x.dim(1), x.dim(2)});
  std::vector<int32_t> argmax(static_cast<size_t>(BD), 0);
  std::copy_n(x.data(), BD, y.data());
  for (int64_t t = 1; t < T; ++t) {
    const float* xt = x.data() + t * BD;
    for (int64_t k = 0; k < BD; ++k)
      if (xt[k] > y[k] || (std::isnan(xt[k]) && !std::isnan(y[k]))) {  // NaN wins, as in torch.max
        y[k] = xt[k];
        argmax[static_cast<size_t>(k)] = static_cast<int32_t>(t);
      }
  }
  if (cache) {
    cache->input_shape = x.shape();
    cache->argmax = std::move(argmax);
  }
  return y;
}

void max_over_steps_backward(const Tensor& dy, const StepMaxCache& cache, Tensor& dx) {
  check_shape(dy, {cache.input_shape[1], cache.input_shape[2]}, "max_over_steps", "dy");
  reuse_or_allocate(dx, cache.input_shape);
  dx.fill(0.0f);
  const int64_t BD = dy.numel();
  for (int64_t k = 0; k < BD; ++k) dx[cache.argmax[static_cast<size_t>(k)] * BD + k] = dy[k];
}

// ---------------------------------------------------------------------------------------------
// GFTM
// ---------------------------------------------------------------------------------------------
namespace {
// (B, n) ⊙ [mask > 0], the ReLU backward given the ReLU output.
Tensor relu_backward(const Tensor& dy, const Tensor& relu_output) {
  Tensor dx(dy.shape());
  dx.vector() = (relu_output.vector().array() > 0.0f).select(dy.vector(), 0.0f);
  return dx;
}
}  // namespace

Gftm::Gftm(ParameterStore& store, GftmConfig config, Rng& rng)
    : config_(config),
      lstm_(store, "gftm.lstm", {.input_size = config.history_features, .hidden_size = config.hidden}, rng),
      gru_(store, "gftm.gru", {.input_size = config.history_features, .hidden_size = config.hidden}, rng),
      fusion_(store, "gftm.fusion", {.in_features = 2 * config.hidden, .out_features = config.hidden}, rng) {}

bool Gftm::trainable() const {
  // Any parameter of the three branches; the fusion layer's weight stands for its module.
  return lstm_.backward_needed() || gru_.backward_needed() || fusion_.weight().requires_grad() ||
         fusion_.bias().requires_grad();
}

Tensor Gftm::forward(const Tensor& history, GftmCache* cache) const {
  check_shape(history, {-1, -1, config_.history_features}, "gftm", "history");
  const int64_t B = history.dim(0), d = config_.hidden;
  GftmCache local;
  GftmCache& c = cache ? *cache : local;
  const Tensor lstm_max = max_over_steps_forward(lstm_.forward_time_major(history, c.lstm), &c.lstm_max);  // (B, d)
  const Tensor gru_max = max_over_steps_forward(gru_.forward_time_major(history, c.gru), &c.gru_max);      // (B, d)
  Tensor joined({B, 2 * d});
  joined.matrix().leftCols(d) = lstm_max.matrix();
  joined.matrix().rightCols(d) = gru_max.matrix();
  Tensor prior = fusion_.forward(joined, &c.fusion);
  prior.vector() = prior.vector().cwiseMax(0.0f);
  if (cache) c.prior = prior;
  return prior;
}

void Gftm::backward(const Tensor& dprior, GftmCache& cache) const {
  if (!trainable()) return;
  const int64_t d = config_.hidden;
  check_shape(dprior, cache.prior.shape(), "gftm", "dprior");
  const bool branches = lstm_.backward_needed() || gru_.backward_needed();
  const Tensor djoined = fusion_.backward(relu_backward(dprior, cache.prior), cache.fusion, branches);
  if (!branches) return;
  const int64_t B = dprior.dim(0);
  Tensor dlstm({B, d}), dgru({B, d});
  dlstm.matrix() = djoined.matrix().leftCols(d);
  dgru.matrix() = djoined.matrix().rightCols(d);
  max_over_steps_backward(dlstm, cache.lstm_max, cache.branch_grad);
  lstm_.backward_time_major(cache.branch_grad, cache.lstm, false);
  max_over_steps_backward(dgru, cache.gru_max, cache.branch_grad);
  gru_.backward_time_major(cache.branch_grad, cache.gru, false);
}

// ---------------------------------------------------------------------------------------------
// Pre-training head
// ---------------------------------------------------------------------------------------------
GftmHead::GftmHead(ParameterStore& store, const GftmConfig& config, Rng& rng)
    : config_(config),
      hidden_(store, "gftm_head.0", {.in_features = config.hidden, .out_features = 2 * config.hidden}, rng),
      output_(store, "gftm_head.2",
              {.in_features = 2 * config.hidden, .out_features = config.future_steps * config.future_features}, rng) {}

Tensor GftmHead::forward(const Tensor& prior, GftmHeadCache* cache) const {
  Tensor hidden = hidden_.forward(prior, cache ? &cache->hidden : nullptr);
  hidden.vector() = hidden.vector().cwiseMax(0.0f);
  Tensor future = output_.forward(hidden, cache ? &cache->output : nullptr);
  if (cache) cache->hidden_activation = std::move(hidden);
  return std::move(future).reshaped({prior.dim(0), config_.future_steps, config_.future_features});
}

Tensor GftmHead::backward(const Tensor& dfuture, const GftmHeadCache& cache) const {
  const Tensor dflat = dfuture.reshaped({dfuture.dim(0), config_.future_steps * config_.future_features});
  const Tensor dhidden = output_.backward(dflat, cache.output, true);
  return hidden_.backward(relu_backward(dhidden, cache.hidden_activation), cache.hidden, true);
}

// ---------------------------------------------------------------------------------------------
// L_Plan
// ---------------------------------------------------------------------------------------------
namespace {
// Columns [first, first + count) of a (B, S, F) trajectory as a (B, S, count) tensor.
Tensor trajectory_columns(const Tensor& x, int64_t first, int64_t count) {
  const int64_t rows = x.dim(0) * x.dim(1), F = x.dim(2);
  Tensor out({x.dim(0), x.dim(1), count});
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t k = 0; k < count; ++k) out[r * count + k] = x[r * F + first + k];
  return out;
}
}  // namespace

float plan_loss_forward(const Tensor& predicted, const Tensor& target, PlanLossCache* cache) {
  check_shape(predicted, {-1, -1, 3}, "plan_loss", "predicted");
  check_shape(target, predicted.shape(), "plan_loss", "target");
  const float position = smooth_l1_forward(trajectory_columns(predicted, 0, 2), trajectory_columns(target, 0, 2),
                                           cache ? &cache->position : nullptr, "plan_loss (xy)");
  const float heading = smooth_l1_forward(trajectory_columns(predicted, 2, 1), trajectory_columns(target, 2, 1),
                                          cache ? &cache->heading : nullptr, "plan_loss (heading)");
  if (cache) cache->shape = predicted.shape();
  return position + heading;
}

Tensor plan_loss_backward(float dloss, const PlanLossCache& cache) {
  const Tensor dxy = smooth_l1_backward(dloss, cache.position);  // (B, S, 2)
  const Tensor dpsi = smooth_l1_backward(dloss, cache.heading);  // (B, S, 1)
  Tensor d(cache.shape);
  const int64_t rows = d.numel() / 3;
  for (int64_t r = 0; r < rows; ++r) {
    d[r * 3] = dxy[r * 2];
    d[r * 3 + 1] = dxy[r * 2 + 1];
    d[r * 3 + 2] = dpsi[r];
  }
  return d;
}

}  // namespace up
